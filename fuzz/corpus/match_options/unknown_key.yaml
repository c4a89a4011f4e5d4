coarse.blurpx: 2
