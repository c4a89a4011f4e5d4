# layer scene: not built yet
