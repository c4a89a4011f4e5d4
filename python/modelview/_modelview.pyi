"""Type stubs of modelview._modelview (written by python/tools/make_stubs.py; do not edit)."""

from typing import Any, Callable, Dict, Iterator, List, Optional, Sequence, Tuple, Union, overload

import numpy

class CancelToken:
    """Cancels a running match or recognize from another thread: token.cancel()."""
    def __init__(self) -> None:
        ...
    def cancel(self) -> None:
        ...
    @property
    def cancelled(self) -> bool:
        ...

class InputError(ValueError):
    """Bad input (a file, an option, an argument): the message names the file (or '<argument>') and the problem, as the command line prints it. Attributes: file, key, problem."""
    file: str
    key: str
    problem: str

class MatchErrorFunction:
    """The match error (eq 9-15) around the scene's pose: what the search minimises. params are relative to
that pose: dx, dy, dz (m, platform frame), dheading, dpitch, droll (rad), flir_dx, flir_dy, ladar_dx,
ladar_dy (m), color_su_scale, color_sv_scale."""
    def __init__(self, scene: Scene, data: SceneData = ..., options: Any = ...) -> None:
        ...
    def __call__(self, params: Any) -> float:
        """The total error at params (12 numbers, or a dict of names)."""
    def terms(self, params: Any) -> dict:
        """Every term at params."""

class MatchOptions:
    """Every tunable of a match by name (docs/matching.md); modelview.match_options builds one."""
    def get(self, key: str) -> str:
        """The value as text."""
    def set(self, key: str, value: Any) -> None:
        ...
    def to_dict(self) -> dict:
        """{dotted key: value as text}, every field."""
    @property
    def text(self) -> str:
        ...

class MatchResult:
    """What a match found."""
    @property
    def scene(self) -> Scene:
        ...
    @property
    def rig(self) -> Rig:
        ...
    @property
    def verdict(self) -> str:
        ...
    @property
    def reason(self) -> str:
        ...
    @property
    def record(self) -> dict:
        ...
    @property
    def errors(self) -> Any:
        ...
    @property
    def start_errors(self) -> Any:
        ...
    @property
    def terms(self) -> dict:
        ...
    @property
    def start_terms(self) -> dict:
        ...
    @property
    def params(self) -> dict:
        ...
    @property
    def offsets_px(self) -> dict:
        ...
    @property
    def success(self) -> Any:
        ...
    @property
    def evaluations(self) -> int:
        ...
    @property
    def cancelled(self) -> bool:
        ...
    @property
    def seconds(self) -> float:
        ...
    def save(self, path: str) -> None:
        """Writes the result scene atomically; refused when path is a file the scene reads."""

class Model:
    """A CAD model as a boundary representation: vertices, planar faces (triangulated), edges
between faces, and surfaces (parts) with materials. Model frame: +x nose, +y up, +z right;
metres. Arrays are read-only views of the model (no copy) where noted."""
    @property
    def name(self) -> str:
        ...
    @property
    def vertices(self) -> numpy.ndarray:
        ...
    @property
    def edges(self) -> numpy.ndarray:
        ...
    @property
    def edge_faces(self) -> numpy.ndarray:
        ...
    @property
    def triangles(self) -> numpy.ndarray:
        ...
    @property
    def face_normals(self) -> numpy.ndarray:
        ...
    @property
    def face_surfaces(self) -> numpy.ndarray:
        ...
    @property
    def surfaces(self) -> list:
        ...
    @property
    def bbox_min(self) -> numpy.ndarray:
        ...
    @property
    def bbox_max(self) -> numpy.ndarray:
        ...
    @property
    def size(self) -> numpy.ndarray:
        ...
    @property
    def face_count(self) -> int:
        ...
    @property
    def triangle_count(self) -> int:
        ...

class ModelEntry:
    """A scene's model: name, source (builtin:NAME or a file) and pose in W."""
    @property
    def name(self) -> str:
        ...
    @property
    def source(self) -> str:
        ...
    @property
    def world_from_model(self) -> Rigid3:
        ...

class Pinhole:
    """A pinhole camera (eq 1): u = su X/Z + tu, v = sv Y/Z + tv (pixels; sensor frame +Z forward, +X
right, +Y down), with optional Brown-Conrady distortion (k1, k2, p1, p2, k3)."""
    def __init__(self, su: float, sv: float, tu: float, tv: float, width: int, height: int, distortion: Any = ...) -> None:
        ...
    @property
    def su(self) -> float:
        ...
    @property
    def sv(self) -> float:
        ...
    @property
    def tu(self) -> float:
        ...
    @property
    def tv(self) -> float:
        ...
    @property
    def width(self) -> int:
        ...
    @property
    def height(self) -> int:
        ...
    @property
    def distortion(self) -> List[float]:
        ...
    @property
    def matrix(self) -> numpy.ndarray:
        ...
    @property
    def horizontal_fov(self) -> float:
        ...
    @property
    def vertical_fov(self) -> float:
        ...
    def __eq__(self, arg0: Pinhole) -> bool:
        ...
    def project(self, points_in_sensor: numpy.ndarray) -> numpy.ndarray:
        """Pixels (n, 2) (u column, v row) of points (n, 3) in the sensor frame (metres); NaN rows for points
the sensor cannot image (behind a pinhole, beyond a lidar's range, not finite)."""
    def pixel_ray(self, pixels: numpy.ndarray) -> numpy.ndarray:
        """Unit ray directions (n, 3), sensor frame, through pixels (n, 2); NaN rows for NaN pixels."""
    def back_project(self, pixels: numpy.ndarray, ranges_m: numpy.ndarray) -> numpy.ndarray:
        """Eq 16's D(u, v, D): the points (n, 3), sensor frame, metres, at distance ranges_m (n,) from the
sensor centre along each pixel's ray (NaN rows for NaN input)."""
    @property
    def image_size(self) -> numpy.ndarray:
        ...
    def footprint_m(self, range_m: float) -> float:
        """The pixel's footprint (metres) at range_m."""

class PredictedEdges:
    """Visible model edge runs for one sensor and pose. Arrays (one row per run) are
read-only views of the result."""
    def __len__(self) -> int:
        ...
    @property
    def a_pixel(self) -> numpy.ndarray:
        ...
    @property
    def b_pixel(self) -> numpy.ndarray:
        ...
    @property
    def a_world(self) -> numpy.ndarray:
        ...
    @property
    def b_world(self) -> numpy.ndarray:
        ...
    @property
    def outward_normal(self) -> numpy.ndarray:
        ...
    @property
    def edge(self) -> numpy.ndarray:
        ...
    @property
    def s(self) -> numpy.ndarray:
        ...
    @property
    def kind(self) -> numpy.ndarray:
        ...
    @property
    def hidden_edges(self) -> int:
        ...
    @property
    def behind_sensor(self) -> int:
        ...
    @property
    def rays_cast(self) -> int:
        ...

class Predictor:
    """Predicts a model's visible features for any pose (paper section 3.3): builds its ray-tracing BVH once.
Poses: sensor_from_world (x_in_sensor = sensor_from_world * x_in_world) and world_from_model, metres."""
    def __init__(self, model: Model, surface_model: Model = ...) -> None:
        """Edges from model; range samples from surface_model when given (the same object, same frame)."""
    def predict_edges(self, sensor: Pinhole, sensor_from_world: Rigid3, world_from_model: Rigid3 = ...) -> PredictedEdges:
        """The visible silhouette and internal edge runs (clipped by ray casting), projected by eq 8."""
    def sample_surface(self, range_sensor: Pinhole, range_from_world: Rigid3, world_from_model: Rigid3 = ...) -> SampledSurface:
        """One ray per range pixel centre; the pixels whose ray hits the model."""

class Recognition:
    """Which model is where: the ranked candidates."""
    @property
    def verdict(self) -> str:
        ...
    @property
    def candidates(self) -> list:
        ...
    @property
    def cancelled(self) -> bool:
        ...
    @property
    def fits(self) -> int:
        ...
    @property
    def seconds(self) -> dict:
        ...
    def scene(self, choice: List[int] = ...) -> Scene:
        """The scene with its models replaced by one hypothesis per candidate: choice[k] the rank shown at
candidate k (-1 none); empty: each matched or ambiguous candidate's best."""

class Renderer:
    """A headless OpenGL renderer (EGL; Mesa's llvmpipe without a GPU)."""
    def __init__(self, samples: int = ...) -> None:
        ...
    @property
    def description(self) -> str:
        ...
    def render(self, views: Views, display: str, width: Any = ..., height: Any = ..., **kwargs) -> Any:
        """The display as (h, w, 3) uint8 RGB, row 0 at the top. Image displays keep their image's size (the
LADAR upscaled) unless width and height are both given; 3-D views default to 1280 x 720. View options
as keywords: azimuth_deg, elevation_deg, distance_m, point_of_interest (W, m), gamma, fusion_depth_m,
constant_depth, zoom_to_model, palette, thermal_palette."""

class Rig:
    """The coupled transform network of paper section 5.2: x_in_sensor = sensor_from_platform *
platform_from_world * x_in_world (eq 3). Setting one sensor's pose moves the platform so every
sensor-to-sensor transform is kept. Sensors are named by index or name."""
    def __init__(self, mode: RigMode = ...) -> None:
        ...
    @staticmethod
    def fort_carson() -> Rig:
        """The paper's rig (Table 1): color, flir, ladar."""
    @property
    def mode(self) -> RigMode:
        ...
    def add_sensor(self, sensor: RigSensor) -> int:
        """Adds a sensor; returns its index."""
    @property
    def sensors(self) -> List[RigSensor]:
        ...
    @property
    def sensor_names(self) -> List[str]:
        ...
    def sensor(self, sensor: Any) -> RigSensor:
        ...
    @property
    def platform_from_world(self) -> Rigid3:
        ...
    @platform_from_world.setter
    def platform_from_world(self, value: Rigid3) -> None: ...
    def sensor_from_world(self, sensor: Any) -> Rigid3:
        """M_{W,A} (eq 3-4)."""
    def set_sensor_from_world(self, sensor: Any, sensor_from_world: Rigid3) -> None:
        """Sets M_{W,A}; the platform moves so every sensor-to-sensor transform stays (the coupled network)."""
    def sensor_from_sensor(self, b: Any, a: Any) -> Rigid3:
        """M_{A,B} = b_from_a (eq 5-6)."""
    def xy_offset(self, sensor: Any) -> numpy.ndarray:
        """The mounting's XY translation T_{A,x}, T_{A,y} (metres; the sensor sits at minus it)."""
    def set_xy_offset(self, sensor: Any, xy_m: Any) -> None:
        ...
    def set_sensor_from_platform(self, sensor: Any, sensor_from_platform: Rigid3) -> None:
        ...
    def set_intrinsics(self, sensor: Any, pinhole: Pinhole) -> None:
        ...

class RigMode:
    """constrained: the paper's rig, every mounting a pure XY translation (eq 4-6); full: any mounting.

Members:

  constrained

  full"""
    constrained: RigMode
    full: RigMode
    def __init__(self, value: int) -> None: ...
    @property
    def value(self) -> int: ...
    @property
    def name(self) -> str: ...

class RigSensor:
    """One sensor of a rig: name, kind, imaging model and mounting (sensor_from_platform)."""
    def __init__(self, name: str, kind: SensorKind, model: Union[Pinhole, SpinningLidar, UnorderedPoints], sensor_from_platform: Rigid3 = ...) -> None:
        ...
    @property
    def name(self) -> str:
        ...
    @property
    def kind(self) -> SensorKind:
        ...
    @property
    def model(self) -> Union[Pinhole, SpinningLidar, UnorderedPoints]:
        ...
    @property
    def sensor_from_platform(self) -> Rigid3:
        ...

class Rigid3:
    """A rigid motion b_from_a carrying points from frame a into frame b: x_in_b = R x_in_a + t (metres).
Compose right to left: c_from_a = c_from_b * b_from_a."""
    def __init__(self, rotation: Any = ..., translation: Any = ...) -> None:
        """rotation: a 3x3 rotation matrix or a quaternion (w, x, y, z); translation: 3 metres. Identity by default."""
    @staticmethod
    def from_heading_pitch_roll(heading: float, pitch: float = ..., roll: float = ..., translation: Any = ...) -> Rigid3:
        """Vehicle attitude R = Ry(heading) Rz(pitch) Rx(roll), radians (model frame: +x nose, +y up, +z right)."""
    @staticmethod
    def from_matrix(matrix: numpy.ndarray) -> Rigid3:
        """From a 4x4 homogeneous matrix (the paper's M, eq 3-4)."""
    @property
    def translation(self) -> numpy.ndarray:
        ...
    @property
    def quaternion_wxyz(self) -> numpy.ndarray:
        ...
    @property
    def rotation_matrix(self) -> numpy.ndarray:
        ...
    @property
    def matrix(self) -> numpy.ndarray:
        ...
    @property
    def heading_pitch_roll(self) -> numpy.ndarray:
        ...
    def inverse(self) -> Rigid3:
        """a_from_b."""
    def __mul__(self, arg0: Rigid3) -> Rigid3:
        ...
    def apply(self, points: numpy.ndarray) -> numpy.ndarray:
        """x_in_b (n, 3) for points x_in_a (n, 3), metres."""
    def is_approx(self, other: Rigid3, tol: float = ...) -> bool:
        """Within tol metres per translation component and tol radians of rotation."""

class SampledSurface:
    """The model hit through each range pixel centre (one row per hit pixel, row-major);
read-only views."""
    def __len__(self) -> int:
        ...
    @property
    def width(self) -> int:
        ...
    @property
    def height(self) -> int:
        ...
    @property
    def uv(self) -> numpy.ndarray:
        ...
    @property
    def p_world(self) -> numpy.ndarray:
        ...
    @property
    def p_sensor(self) -> numpy.ndarray:
        ...
    @property
    def range_m(self) -> numpy.ndarray:
        ...
    @property
    def face(self) -> numpy.ndarray:
        ...
    @property
    def surface(self) -> numpy.ndarray:
        ...
    @property
    def rays_cast(self) -> int:
        ...

class Scene:
    """A scene file in memory (docs/scene-format.md): the rig's sensors, their data files, the models
and their poses in the world frame W, and the truth when known. Edit it through set_rig (the
coupled network), set_model_pose, add_sensor and add_model; save writes it atomically."""
    def __init__(self, rig_mode: RigMode = ...) -> None:
        """An empty scene (no sensors, no models)."""
    @staticmethod
    def load(path: str) -> Scene:
        """Reads and validates a scene file (InputError naming the key)."""
    @staticmethod
    def parse(yaml_text: str, path_for_messages: str = ...) -> Scene:
        ...
    @property
    def path(self) -> str:
        ...
    @path.setter
    def path(self, value: str) -> None: ...
    @property
    def rig_mode(self) -> RigMode:
        ...
    @property
    def platform_from_world(self) -> Rigid3:
        ...
    @platform_from_world.setter
    def platform_from_world(self, value: Rigid3) -> None: ...
    def rig(self) -> Rig:
        """The rig of the scene's sensors at its platform_from_world (a copy)."""
    def set_rig(self, rig: Rig) -> None:
        """Writes a rig's platform_from_world and sensors (mountings, models) back; same sensors, same order."""
    @property
    def sensor_names(self) -> List[str]:
        ...
    def data_file(self, sensor: str) -> str:
        """The sensor's data file, resolved ('' for none)."""
    def add_sensor(self, sensor: RigSensor, data_file: str = ...) -> None:
        """Adds a sensor and its data file (relative to the scene's folder, or absolute; '' for none)."""
    @property
    def models(self) -> List[ModelEntry]:
        ...
    def add_model(self, name: str, source: str, world_from_model: Rigid3 = ...) -> None:
        """Adds a model: source 'builtin:NAME' or a model file (relative to the scene's folder or absolute)."""
    def set_model_pose(self, model: Any, world_from_model: Rigid3) -> None:
        ...
    @property
    def truth(self) -> Any:
        ...
    @property
    def match_record(self) -> Any:
        ...
    def input_files(self) -> List[str]:
        """Every file this scene reads, resolved."""
    def to_yaml(self) -> str:
        ...
    def save(self, path: str, overwrite_scene_file: bool = ...) -> None:
        """Writes the scene atomically; relative paths are rewritten for the new folder. Refused (InputError):
a path that is one of its data or model files, or its own file unless overwrite_scene_file."""

class SceneData:
    """A scene's models and sensor data in memory. images, ranges and clouds are numpy views
of these buffers (no copy); images are writable, and a write is what a later match or
render of this data sees."""
    def __init__(self) -> None:
        """Empty: fill it with set_image, set_range and set_models (a scene built from arrays)."""
    @property
    def images(self) -> dict:
        ...
    def image_address(self, sensor: str) -> int:
        """The address of the image's pixel buffer in C++ (to check that views share it)."""
    @property
    def ranges(self) -> dict:
        ...
    @property
    def clouds(self) -> dict:
        ...
    @property
    def models(self) -> List[Model]:
        ...
    def set_image(self, sensor: str, image: numpy.ndarray) -> None:
        """A colour (h, w, 3) uint8 RGB or thermal (h, w) uint8/uint16 image, copied."""
    def set_range(self, sensor: str, range_m: numpy.ndarray) -> None:
        """A (h, w) float32 range image in metres (NaN, <= 0: no return), copied."""
    def set_models(self, models: List[Model]) -> None:
        """One model per scene model, in order (copied)."""

class SensorKind:
    """What a sensor records: colour, thermal (FLIR) or range.

Members:

  color

  thermal

  range"""
    color: SensorKind
    thermal: SensorKind
    range: SensorKind
    def __init__(self, value: int) -> None: ...
    @property
    def value(self) -> int: ...
    @property
    def name(self) -> str: ...

class SimFrame:
    """One simulated frame in memory. Image arrays are views of the frame's buffers (no copy)."""
    @property
    def color(self) -> Any:
        ...
    @property
    def color_mask(self) -> Any:
        ...
    @property
    def thermal(self) -> Any:
        ...
    @property
    def thermal_kelvin(self) -> Any:
        ...
    @property
    def thermal_mask(self) -> Any:
        ...
    @property
    def range_m(self) -> numpy.ndarray:
        ...
    @property
    def range_truth_m(self) -> numpy.ndarray:
        ...
    @property
    def range_mask(self) -> Any:
        ...
    @property
    def range_raw(self) -> Any:
        ...
    def image_address(self, which: str) -> int:
        """The C++ pixel buffer's address (to check that the views share it)."""
    @property
    def rig(self) -> Rig:
        ...
    @property
    def model_names(self) -> List[str]:
        ...
    @property
    def world_from_model(self) -> List[Rigid3]:
        ...
    @property
    def model_size(self) -> List[numpy.ndarray]:
        ...
    @property
    def options(self) -> SimOptions:
        ...
    @property
    def depression_rad(self) -> float:
        ...
    @property
    def sun_in_world(self) -> numpy.ndarray:
        ...
    @property
    def air_temperature_k(self) -> float:
        ...
    def scene(self, scene_path: str = ...) -> Scene:
        """The frame's scene (with truth) as if saved at scene_path; match it with data()."""
    def data(self) -> SceneData:
        """The frame's images, range and models as SceneData (the images share the frame's buffers)."""
    def write(self, dir: str) -> None:
        """Writes the frame folder (scene.yaml, images, truth); refuses a folder holding other files."""

class SimOptions:
    """What to simulate (sim/options.h); keyword arguments set fields by name. Assign vehicles as
a whole list (items are copies). validate() raises InputError naming the field."""
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def seed(self) -> int:
        ...
    @seed.setter
    def seed(self, value: int) -> None: ...
    @property
    def vehicles(self) -> List[SimVehicle]:
        ...
    @vehicles.setter
    def vehicles(self, value: List[SimVehicle]) -> None: ...
    @property
    def range_m(self) -> float:
        ...
    @range_m.setter
    def range_m(self, value: float) -> None: ...
    @property
    def heading_rad(self) -> float:
        ...
    @heading_rad.setter
    def heading_rad(self, value: float) -> None: ...
    @property
    def mast_height_m(self) -> float:
        ...
    @mast_height_m.setter
    def mast_height_m(self, value: float) -> None: ...
    @property
    def bearing_rad(self) -> float:
        ...
    @bearing_rad.setter
    def bearing_rad(self, value: float) -> None: ...
    @property
    def time_hours(self) -> float:
        ...
    @time_hours.setter
    def time_hours(self, value: float) -> None: ...
    @property
    def day_of_year(self) -> int:
        ...
    @day_of_year.setter
    def day_of_year(self, value: int) -> None: ...
    @property
    def latitude_rad(self) -> float:
        ...
    @latitude_rad.setter
    def latitude_rad(self, value: float) -> None: ...
    @property
    def clutter(self) -> bool:
        ...
    @clutter.setter
    def clutter(self, value: bool) -> None: ...
    @property
    def terrain_relief_m(self) -> float:
        ...
    @terrain_relief_m.setter
    def terrain_relief_m(self, value: float) -> None: ...
    @property
    def color_noise_dn(self) -> float:
        ...
    @color_noise_dn.setter
    def color_noise_dn(self, value: float) -> None: ...
    @property
    def thermal_bits(self) -> int:
        ...
    @thermal_bits.setter
    def thermal_bits(self, value: int) -> None: ...
    @property
    def thermal_netd_k(self) -> float:
        ...
    @thermal_netd_k.setter
    def thermal_netd_k(self, value: float) -> None: ...
    @property
    def ladar_sigma_m(self) -> float:
        ...
    @ladar_sigma_m.setter
    def ladar_sigma_m(self, value: float) -> None: ...
    @property
    def ladar_dropout(self) -> float:
        ...
    @ladar_dropout.setter
    def ladar_dropout(self, value: float) -> None: ...
    def validate(self) -> None:
        ...
    def dataset_frame(self, index: int) -> SimOptions:
        """The options of frame `index` of a data set from these: seed, vehicle, heading, range (80-150 m),
bearing and time vary by hash of (seed, index)."""

class SimVehicle:
    """A vehicle to simulate: a built-in (builtin) or a model file (model_path); after the first,
where it stands (x_m, z_m in W, heading_rad)."""
    def __init__(self, **kwargs) -> None:
        ...
    @property
    def builtin(self) -> str:
        ...
    @builtin.setter
    def builtin(self, value: str) -> None: ...
    @property
    def model_path(self) -> str:
        ...
    @model_path.setter
    def model_path(self, value: str) -> None: ...
    @property
    def x_m(self) -> float:
        ...
    @x_m.setter
    def x_m(self, value: float) -> None: ...
    @property
    def z_m(self) -> float:
        ...
    @z_m.setter
    def z_m(self, value: float) -> None: ...
    @property
    def heading_rad(self) -> float:
        ...
    @heading_rad.setter
    def heading_rad(self, value: float) -> None: ...
    @property
    def height_above_ground_m(self) -> float:
        ...
    @height_above_ground_m.setter
    def height_above_ground_m(self, value: float) -> None: ...
    @property
    def up(self) -> str:
        ...
    @up.setter
    def up(self, value: str) -> None: ...
    @property
    def forward(self) -> str:
        ...
    @forward.setter
    def forward(self, value: str) -> None: ...
    @property
    def metres_per_unit(self) -> float:
        ...
    @metres_per_unit.setter
    def metres_per_unit(self, value: float) -> None: ...

class SpinningLidar:
    """A spinning lidar: one row per beam (elevation), one column per azimuth step."""
    def __init__(self, beam_elevation_deg: List[float], azimuth_count: int, max_range_m: float = ...) -> None:
        """A full turn of azimuth_count columns; beams top first, degrees."""
    @property
    def rows(self) -> int:
        ...
    @property
    def cols(self) -> int:
        ...
    @property
    def max_range_m(self) -> float:
        ...
    @property
    def beam_elevation_rad(self) -> List[float]:
        ...
    def project(self, points_in_sensor: numpy.ndarray) -> numpy.ndarray:
        """Pixels (n, 2) (u column, v row) of points (n, 3) in the sensor frame (metres); NaN rows for points
the sensor cannot image (behind a pinhole, beyond a lidar's range, not finite)."""
    def pixel_ray(self, pixels: numpy.ndarray) -> numpy.ndarray:
        """Unit ray directions (n, 3), sensor frame, through pixels (n, 2); NaN rows for NaN pixels."""
    def back_project(self, pixels: numpy.ndarray, ranges_m: numpy.ndarray) -> numpy.ndarray:
        """Eq 16's D(u, v, D): the points (n, 3), sensor frame, metres, at distance ranges_m (n,) from the
sensor centre along each pixel's ray (NaN rows for NaN input)."""
    @property
    def image_size(self) -> numpy.ndarray:
        ...
    def footprint_m(self, range_m: float) -> float:
        """The pixel's footprint (metres) at range_m."""

class UnorderedPoints:
    """A range sensor of unordered points, imaged on a sphere of resolution_deg pixels."""
    def __init__(self, resolution_deg: float = ..., max_range_m: float = ...) -> None:
        ...
    @property
    def max_range_m(self) -> float:
        ...
    def project(self, points_in_sensor: numpy.ndarray) -> numpy.ndarray:
        """Pixels (n, 2) (u column, v row) of points (n, 3) in the sensor frame (metres); NaN rows for points
the sensor cannot image (behind a pinhole, beyond a lidar's range, not finite)."""
    def pixel_ray(self, pixels: numpy.ndarray) -> numpy.ndarray:
        """Unit ray directions (n, 3), sensor frame, through pixels (n, 2); NaN rows for NaN pixels."""
    def back_project(self, pixels: numpy.ndarray, ranges_m: numpy.ndarray) -> numpy.ndarray:
        """Eq 16's D(u, v, D): the points (n, 3), sensor frame, metres, at distance ranges_m (n,) from the
sensor centre along each pixel's ray (NaN rows for NaN input)."""
    @property
    def image_size(self) -> numpy.ndarray:
        ...
    def footprint_m(self, range_m: float) -> float:
        """The pixel's footprint (metres) at range_m."""

class Views:
    """Every display of one scene: loads its data once and predicts the model's features for the rig."""
    def __init__(self, scene: Scene, data: SceneData = ...) -> None:
        ...
    def unavailable_reason(self, display: str) -> str:
        """Why a display cannot be built from this scene, or ''."""
    @property
    def rig(self) -> Rig:
        ...
    def set_rig(self, rig: Rig) -> None:
        """Moves the rig (pose, offsets) and re-predicts the features."""
    @property
    def model_depth(self) -> float:
        ...

def builtin_model(name: str) -> Model:
    """A built-in vehicle model by name (InputError naming the known ones otherwise)."""
def builtin_model_names() -> List[str]:
    """Names of the built-in models (builtin_model)."""
def default_scene() -> Scene:
    """The built-in default: the paper's rig and the APC at 100 m (no data)."""
def displays() -> list:
    """The display catalog: name, title, needs (the sensor data it needs), three_d."""
def fuse_hsv(color_rgb: numpy.ndarray, flir: numpy.ndarray, color: Pinhole, flir_sensor: Pinhole, flir_from_color: Rigid3, depth_m: Any, mode: str = ..., gamma: float = ...) -> Any:
    """HSV fusion (eq 20-21): each colour pixel takes the FLIR pixel eq 19 maps it to at depth_m (metres: one
value, or a float32 (height, width) map per colour pixel; NaN or <= 0 there falls back to 100 m).
color_rgb (h, w, 3) uint8 RGB, flir (h', w') uint8 or uint16; returns (h, w, 3) uint8 RGB."""
def import_cloud_with_camera(cloud: str, image: str, intrinsics_json: str, extrinsic_json: str, scene_path: str, unordered: bool = ...) -> Scene:
    """A lidar sweep and a camera with OpenCalib-style intrinsics and extrinsic JSON as a scene."""
def import_kitti(dir: str, frame: str, scene_path: str, library: Any = ...) -> Scene:
    """A KITTI object-detection frame (calib, image_2, velodyne, label_2 under dir) imported as modelview import
does: writes scene_path (and each labelled vehicle's box as boxes/N_CLASS.obj beside it, or the library's
model for its class when a library file is given) and returns the scene."""
def import_nuscenes(info_json: str, scene_path: str, library: Any = ...) -> Scene:
    """A nuScenes sample (its info JSON: the lidar sweep, six cameras, boxes) imported as import_kitti does."""
def load_model(path: str, up: Any = ..., forward: Any = ..., metres_per_unit: Any = ..., recentre: bool = ..., object: str = ..., cache_dir: Any = ...) -> Model:
    """A model from a mesh file (OBJ, PLY, STL, glTF, ... through assimp) or a BRL-CAD .asc database
(object: the top object to evaluate). up/forward: the file's axes ('+z', ...; the format's defaults
otherwise); metres_per_unit: 0.0254 for inches; cache_dir: where evaluated BRL-CAD booleans are kept
(default ~/.cache/modelview/brlcad; '' for none). InputError naming the file for anything unreadable."""
def load_model_library(path: str) -> List[ModelEntry]:
    """A model library file's entries."""
def load_scene_data(scene: Scene) -> SceneData:
    """Loads every model and data file of the scene (InputError naming the file that fails)."""
def map_pixels(a: Pinhole, b: Pinhole, b_from_a: Rigid3, pixels: numpy.ndarray, depth_m: numpy.ndarray) -> numpy.ndarray:
    """Eq 19: where pixels (n, 2) of sensor a, seen at depth_m (metres along a's axis; one value or (n,)),
fall in sensor b (pixels, (n, 2)); NaN rows behind b or for a depth that is not positive."""
def match(scene: Scene, options: Any = ..., data: SceneData = ..., progress: Any = ..., cancel: CancelToken = ...) -> MatchResult:
    """Coregisters the scene's model with its data (modelview match): options a dict, an options file or
MatchOptions; data the scene's SceneData (loaded from its files when None); progress(step dict) on each
accepted step (step, phase, evaluations, total); cancel a CancelToken another thread may set. The GIL is
released while it runs; an exception raised by progress cancels the match and is raised here."""
def match_option_fields() -> list:
    """Every option: key, doc (with its unit), default."""
def match_options(options: Any = ...) -> MatchOptions:
    """MatchOptions from a dict (dotted or nested keys: {'init': 'perturb', 'coarse': {'blur_px': 2}}), an options
file path, or None (the defaults). Unknown keys and values out of range raise InputError naming them."""
def match_param_names() -> List[str]:
    """The 12 match parameters in order."""
def pixel_map(a: Pinhole, b: Pinhole, b_from_a: Rigid3, depth_m: float) -> numpy.ndarray:
    """For every pixel of a (an (a.height, a.width) int32 array), the row-major index v_b * b.width + u_b of
the nearest pixel of b at constant depth depth_m (eq 19), or -1 outside b."""
def preset_scene(name: str) -> Scene:
    """A named built-in scene ('fort-carson' is default_scene())."""
def read_point_cloud(path: str, max_points: int = ...) -> dict:
    """A point cloud file (PCD, KITTI .bin, nuScenes .pcd.bin, PLY) as {points (n, 3) float32 metres in the
cloud's frame, intensity (n,), ring (n,) or empty, time_s (n,) or empty, dropped_non_finite,
cloud_from_sensor}; read-only views. InputError naming the file for a bad one."""
def recognize(scene: Scene, library: Any, options: Any = ..., data: SceneData = ..., progress: Any = ..., cancel: CancelToken = ...) -> Recognition:
    """Recognition (modelview recognize): library a folder, a library file, or a list of model files and
'builtin:NAME's; options {top_k, refine, threads, max_range_m, range_noise_m, cameras, coregister};
progress(event dict: stage, candidate, model, error, done, total) from the worker threads; cancel a
CancelToken. The GIL is released while it runs."""
def reduce_model(model: Model, footprint_m: float, tolerance_footprints: float = ..., min_part_footprints: float = ...) -> tuple:
    """The feature model for a sensor whose pixel covers footprint_m metres (model/reduce.h): simplified to
tolerance_footprints of surface deviation, parts smaller than min_part_footprints dropped. Returns
(model, report dict)."""
def simulate(options: SimOptions = ...) -> SimFrame:
    """Simulates one frame of the paper's rig (colour, FLIR, LADAR) with its truth."""
def simulate_dataset(options: SimOptions, count: int, root: str, progress: Any = ...) -> None:
    """Writes count varied frames (SimOptions.dataset_frame) as root/frame-NNNN, two in memory at a time;
progress(done, count) after each. modelview.batch runs over the result."""
def standoff_platform_from_world(range_m: float, heading: float, depression: float = ..., pitch: float = ..., roll: float = ...) -> Rigid3:
    """The platform pose viewing the model from range_m metres straight ahead (sensor/rig.h): heading turns the
model about its +y, depression (>= 0 looks down) tilts the platform; radians."""
