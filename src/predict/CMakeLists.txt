# layer predict: not built yet
