# layer raycast: not built yet
