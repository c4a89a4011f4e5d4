# layer view: not built yet
