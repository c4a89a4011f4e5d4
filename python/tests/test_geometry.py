"""Poses, sensor models, eq 19 and HSV fusion against the paper's equations by hand."""

import numpy as np
import pytest

import modelview as mv
from conftest import project_pinhole


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])


def test_pose_composes_inverts_and_applies_as_matrices_do():
    a = mv.Rigid3(rot_y(0.3), [1.0, 2.0, 3.0])
    b = mv.Rigid3.from_heading_pitch_roll(-0.7, 0.1, 0.05, translation=[0.5, -1, 4])
    ab = a * b
    np.testing.assert_allclose(ab.matrix, a.matrix @ b.matrix, atol=1e-12)
    np.testing.assert_allclose(a.inverse().matrix, np.linalg.inv(a.matrix), atol=1e-12)
    x = np.array([[1.0, 0, 0], [0, 5, -2], [3, 3, 3]])
    np.testing.assert_allclose(ab.apply(x), (ab.rotation_matrix @ x.T).T + ab.translation, atol=1e-12)
    # heading turns about +y: the nose (+x) goes to (cos h, 0, -sin h) in Ry(h).
    h = mv.Rigid3.from_heading_pitch_roll(0.4)
    np.testing.assert_allclose(h.rotation_matrix, rot_y(0.4), atol=1e-12)
    np.testing.assert_allclose(b.heading_pitch_roll, [-0.7, 0.1, 0.05], atol=1e-12)
    q = a.quaternion_wxyz
    assert abs(np.linalg.norm(q) - 1) < 1e-12
    np.testing.assert_allclose(mv.Rigid3(q, a.translation).matrix, a.matrix, atol=1e-12)
    np.testing.assert_allclose(mv.Rigid3.from_matrix(a.matrix).matrix, a.matrix, atol=1e-12)


def test_bad_poses_are_refused_naming_the_problem():
    with pytest.raises(ValueError, match="orthonormal"):
        mv.Rigid3(np.eye(3) * 2)
    with pytest.raises(ValueError, match="not finite"):
        mv.Rigid3(None, [0, np.nan, 0])
    with pytest.raises(ValueError, match="10 km"):
        mv.Rigid3(None, [1e19, 0, 0])
    with pytest.raises(ValueError, match="3 numbers"):
        mv.Rigid3(None, [1, 2])
    with pytest.raises(ValueError, match="zero"):
        mv.Rigid3([0, 0, 0, 0])


def test_pinhole_projection_rays_and_back_projection_follow_eq_1_and_16():
    k = mv.Pinhole(su=800, sv=780, tu=359.5, tv=239.5, width=720, height=480)
    pts = np.array([[1.0, -0.5, 20.0], [-3, 2, 50], [0, 0, 5]])
    np.testing.assert_allclose(k.project(pts), project_pinhole(k, pts), atol=1e-9)
    np.testing.assert_allclose(k.matrix, [[800, 0, 359.5], [0, 780, 239.5], [0, 0, 1]])
    behind = k.project([[0.0, 0, -1]])
    assert np.isnan(behind).all()
    px = np.array([[10.0, 20.0], [359.5, 239.5], [700, 470]])
    rays = k.pixel_ray(px)
    np.testing.assert_allclose(np.linalg.norm(rays, axis=1), 1, atol=1e-12)
    np.testing.assert_allclose(project_pinhole(k, rays), px, atol=1e-9)
    ranges = np.array([10.0, 25.0, 100.0])
    back = k.back_project(px, ranges)
    np.testing.assert_allclose(np.linalg.norm(back, axis=1), ranges, atol=1e-9)
    np.testing.assert_allclose(project_pinhole(k, back), px, atol=1e-9)
    assert list(k.image_size) == [720, 480]


def test_eq19_pixel_mapping_by_hand():
    a = mv.Pinhole(su=800, sv=800, tu=360, tv=240, width=720, height=480)
    b = mv.Pinhole(su=400, sv=410, tu=128, tv=127, width=256, height=256)
    tx, ty, z = -0.25, 0.1, 40.0
    b_from_a = mv.Rigid3(None, [tx, ty, 0])
    px = np.array([[100.0, 50.0], [360, 240], [700, 470]])
    expected = np.stack([b.su * (px[:, 0] - a.tu) / a.su + b.tu + b.su * tx / z,
                         b.sv * (px[:, 1] - a.tv) / a.sv + b.tv + b.sv * ty / z], axis=1)
    np.testing.assert_allclose(mv.map_pixels(a, b, b_from_a, px, z), expected, atol=1e-9)
    index = mv.pixel_map(a, b, b_from_a, z)
    assert index.shape == (480, 720)
    u, v = np.rint(expected[1]).astype(int)
    assert index[240, 360] == v * b.width + u
    assert mv.map_pixels(a, b, b_from_a, px, -1.0).shape == (3, 2)
    assert np.isnan(mv.map_pixels(a, b, b_from_a, px, -1.0)).all()


def test_hsv_value_fusion_by_eq_20():
    color = mv.Pinhole(su=100, sv=100, tu=15.5, tv=7.5, width=32, height=16)
    flir = mv.Pinhole(su=100, sv=100, tu=15.5, tv=7.5, width=32, height=16)
    rgb = np.zeros((16, 32, 3), np.uint8)
    rgb[:] = (200, 100, 50)  # V = 200, hue and saturation kept
    f = np.tile(np.arange(32, dtype=np.uint8) * 8, (16, 1))  # F from 0 to 248
    out = mv.fuse_hsv(rgb, f, color, flir, mv.Rigid3(), 50.0, "value", 0.4)
    fnorm = 255.0 * (f - f.min()) / (f.max() - f.min())
    v = 0.4 * fnorm + 0.6 * 200
    expected = rgb * (v / 200.0)[..., None]
    assert out.shape == (16, 32, 3) and out.dtype == np.uint8
    assert np.abs(out.astype(float) - expected).max() <= 1.0
    sat = mv.fuse_hsv(rgb, f, color, flir, mv.Rigid3(), 50.0, "saturation", 0.4)
    assert (sat.max(axis=2) == 200).all()  # V kept in saturation mode


def test_wrong_shapes_dtypes_and_nans_raise_instead_of_crashing():
    k = mv.Pinhole(su=800, sv=780, tu=359.5, tv=239.5, width=720, height=480)
    with pytest.raises(ValueError, match=r"\(n, 3\)"):
        k.project(np.zeros((4, 2)))
    with pytest.raises(ValueError, match=r"\(n, 2\)"):
        k.pixel_ray(np.zeros((2, 2, 2)))
    with pytest.raises(TypeError):
        k.project("not an array")
    with pytest.raises(ValueError, match="3 values"):
        k.back_project(np.zeros((3, 2)), np.zeros(2))
    assert np.isnan(k.project([[np.nan, 0, 1]])).all()
    assert np.isnan(k.back_project([[np.nan, 0]], [np.inf])).all()
    with pytest.raises(mv.InputError) as e:
        mv.Pinhole(su=-1, sv=1, tu=0, tv=0, width=10, height=10)
    assert isinstance(e.value, ValueError) and "su" in str(e.value)
    with pytest.raises(mv.InputError):
        mv.Pinhole(su=1, sv=1, tu=0, tv=0, width=10**9, height=10)
    rgb = np.zeros((16, 32, 3), np.uint8)
    with pytest.raises(ValueError, match="dtype uint8"):
        mv.fuse_hsv(rgb.astype(np.float32), np.zeros((16, 32), np.uint8), k, k, mv.Rigid3(), 10.0)
    with pytest.raises(ValueError, match="shape"):
        mv.fuse_hsv(np.zeros((16, 32), np.uint8), np.zeros((16, 32), np.uint8), k, k, mv.Rigid3(), 10.0)
    with pytest.raises(ValueError, match="colour sensor"):
        mv.fuse_hsv(rgb, np.zeros((16, 32), np.uint8), k, k, mv.Rigid3(), 10.0)
    with pytest.raises(ValueError, match="positive"):
        mv.pixel_map(k, k, mv.Rigid3(), float("nan"))
    with pytest.raises(mv.InputError):
        mv.SpinningLidar([], 0)
