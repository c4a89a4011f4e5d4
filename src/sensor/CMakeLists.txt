# layer sensor: not built yet
