# layer model: not built yet
