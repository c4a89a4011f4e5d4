# layer match: not built yet
