, colour: 3
