# ModelView match options (docs/matching.md): every key with its value.
init: pose  # start: pose (the scene's), truth, perturb (truth moved at random) or headings
seed: 1  # seed of the perturbed start
model: 0  # which scene model to match (index into models) [0, 1e+06]
headings: 12  # init headings: starts every 360/headings degrees [1, 360]
max_evaluations: 20000  # match-error evaluations allowed per local search [1, 1e+07]
parallel: true  # evaluate candidate steps on every core
perturbation.across_m: 1  # object X and Y in the platform frame, metres [0, 100]
perturbation.depth_m: 3  # object Z (depth), metres [0, 100]
perturbation.heading_deg: 15  # heading, degrees [0, 180]
perturbation.pitch_roll_deg: 2  # pitch and roll, degrees [0, 90]
perturbation.flir_px: 4  # FLIR offset, each axis, FLIR pixels at the object's depth [0, 100]
perturbation.ladar_px: 1  # LADAR offset, each axis, LADAR pixels at the object's depth [0, 100]
range_stage.enabled: true  # first a search on the range term alone (position, depth, heading)
range_stage.restarts: 1  # the range stage also runs from the start turned by +-k restart_deg, k = 1..restarts [0, 10]
range_stage.restart_deg: 15  # heading step of the range stage's restarts, degrees [0, 180]
colour_scan.px: 6  # colour-only lateral scan over +-px colour pixels after the range stage (0: off) [0, 50]
colour_scan.step_px: 0.5  # the colour scan's step, colour pixels [0.01, 10]
colour_scan.blur_px: 0.7  # Gaussian sigma of the colour scan's gradients, pixels [0, 20]
coarse.blur_px: 3  # Gaussian sigma of the coarse pass's gradients, pixels (0: no coarse pass) [0, 20]
coarse.flir_blur_px: 1.5  # the coarse pass's FLIR sigma, pixels (< 0: coarse.blur_px) [-1, 20]
coarse.flir_polarity: 1  # FLIR polarity of the coarse pass: +1 object hotter, 0 unsigned [-1, 1]
coarse.floor_factor: 8  # the coarse pass stops at this multiple of the floor steps [1, 1000]
coarse.holds_ladar_offset: true  # the coarse passes hold the LADAR offset the range stage and colour scan placed
restarts.count: 1  # the coarse pass also runs from the start turned by +-k heading_deg, k = 1..count [0, 10]
restarts.heading_deg: 10  # heading step of the restarts, degrees [0, 180]
restarts.floor_factor: 1  # restarts other than the winner stop at this multiple of the coarse floors [1, 1000]
fine.start_factor: 0.25  # the fine pass starts with the initial steps times this [0.001, 10]
fine.from_range_stage: true  # also run the fine pass from the range stage's result and keep the better
offset_scan.enabled: true  # after the search, scan the FLIR offset over its box and the LADAR offset over +-1 px
offset_scan.flir_region: true  # the FLIR offset scans also score the silhouette's region contrast
offset_scan.flir_region_band_px: 3  # width of the band around the silhouette the region contrast compares with, FLIR pixels [0.5, 50]
offset_scan.flir_region_scale: 50  # grey levels of region contrast worth one unit of FLIR term [0.001, 1e+06]
polish.enabled: false  # finish with a Ceres least-squares polish
error.weights.range: 4  # weight of the range term (0: range data not used) [0, 100]
error.weights.color: 1  # weight of the colour term (0: colour not used) [0, 100]
error.weights.flir: 1  # weight of the FLIR term (0: FLIR not used) [0, 100]
error.range.tau_m: 1  # scale of the robust range residual, metres [0.001, 100]
error.range.occluded_cost: 0.5  # cost cap where the data is in front of the model [0, 10]
error.range.occluded_slope: 0.05  # beyond the cap, rise per tau the model lies behind the data [0, 10]
error.range.occluded_max: 0.75  # the most a pixel with the data in front costs [0, 10]
error.range.unexplained_cost: 1  # cost of a return at model range that no model sample explains [0, 10]
error.range.window_px: 3  # how far around the model's pixels unexplained returns count, LADAR pixels [0, 50]
error.range.footprint_samples: 3  # n x n rays per LADAR pixel [1, 16]
error.range.ground_plane: true  # footprint rays also hit the ground plane the object rests on
error.optical.blur_px: 0.7  # Gaussian sigma before the gradient, pixels [0, 20]
error.optical.gradient_upsample: 4  # near the object the gradient is computed on the image upsampled by this factor [1, 8]
error.optical.fine_window_margin_m: 3  # the upsampled window covers the model's motion across, metres [0, 100]
error.optical.flir_blur_px: -1  # the FLIR image's sigma, pixels (< 0: blur_px) [-1, 20]
error.optical.sample_spacing_px: 2  # edge sample spacing along each edge, pixels [0.1, 100]
error.optical.saturation_quantile: 0.95  # quantile of |g| over the image that sets the tanh scale [0.5, 1]
error.optical.match_search_px: 4  # (trace only) how far along the normal to look for the matched image edge, pixels [0, 100]
error.optical.tangential_weight: 1  # score max(0, |g.n| - k |g.t|): k [0, 10]
error.optical.color_internal_edges: true  # the colour term scores internal edges too
error.optical.flir_internal_edges: false  # the FLIR term scores internal edges too
error.optical.flir_polarity: 0  # FLIR polarity of the fine term: +1 object hotter, 0 unsigned [-1, 1]
error.optical.flir_reverse_weight: 0  # with a polarity, the weight of a reversed-polarity gradient [0, 1]
error.optical.flir_signed_share: 0.5  # with polarity 0, the share of each FLIR sample's score from the hot-object score [0, 1]
error.edges.shading_threshold: 0.15  # an internal crease is kept when the Lambertian shading across it differs by more [0, 2]
error.edges.visibility_samples_per_10px: 4  # visibility samples per 10 image pixels of edge [0.1, 100]
error.edges.visibility_tolerance_m: 0.02  # a sample is hidden when something lies this much closer, metres [0, 10]
error.edges.visibility_nudge_m: 0.005  # visibility samples are moved this far off the edge before the ray is cast, metres [0, 1]
error.edges.boundary_precision_px: 0.25  # visibility boundaries are bisected to this precision, pixels [0.01, 100]
error.edges.max_samples_per_edge: 2048  # cap on visibility samples per edge [2, 1e+06]
