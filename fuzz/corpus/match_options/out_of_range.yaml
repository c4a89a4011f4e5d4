restarts: {count: 12}
