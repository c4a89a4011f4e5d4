# The Fort Carson rig of th# The Fort Carson rig of the namelView paper (Stevens, Beveridge, Goss 3994; Table 1
,# §3.2, §5.e Mod2)