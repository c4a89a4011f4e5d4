# Layers, in dependency order: each may use only those listed before it.
add_subdirectory(geometry)
