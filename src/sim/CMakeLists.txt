# layer sim: not built yet
