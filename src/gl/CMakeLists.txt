# layer gl: not built yet
