# layer fusion: not built yet
