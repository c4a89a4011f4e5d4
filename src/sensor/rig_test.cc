#include "sensor/rig.h"

#include <gtest/gtest.h>

#include "sensor/test_files.h"

#include <cmath>
#include <limits>
#include <random>

#include "geometry/error.h"
#include "geometry/fort_carson.h"

namespace mv {
namespace {
using testing_files::catch_input_error;

constexpr int kRigs = 1000;
constexpr double kTol = 1e-9;
const double kNaN = std::numeric_limits<double>::quiet_NaN();

Eigen::Quaterniond random_rotation(std::mt19937_64& rng) {
  std::normal_distribution<double> n;
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized();
}

Eigen::Vector3d random_vector(std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> d(lo, hi);
  return {d(rng), d(rng), d(rng)};
}

// The paper's three sensors with random XY offsets (constrained) or random 6-DOF
// mountings (full), and a random object pose tens to hundreds of metres ahead.
struct RandomRig {
  Rig rig;
  std::vector<Rigid3> mounts;  // sensor_from_platform as chosen, independent of the rig's bookkeeping
};

RandomRig random_rig(std::mt19937_64& rng, RigMode mode) {
  RandomRig r{Rig(mode), {}};
  const char* names[] = {"color", "flir", "ladar"};
  const SensorKind kinds[] = {SensorKind::color, SensorKind::thermal, SensorKind::range};
  const Pinhole intrinsics[] = {fort_carson::color(), fort_carson::flir(), fort_carson::ladar()};
  for (int i = 0; i < 3; ++i) {
    Rigid3 mount;
    if (mode == RigMode::constrained) {
      const Eigen::Vector3d t = random_vector(rng, -1, 1);
      mount = Rigid3::from_translation({t.x(), t.y(), 0});
    } else {
      mount = Rigid3(random_rotation(rng), random_vector(rng, -2, 2));
    }
    r.mounts.push_back(mount);
    r.rig.add_sensor({names[i], kinds[i], intrinsics[i], mount});
  }
  Eigen::Vector3d t = random_vector(rng, -5, 5);
  t.z() = std::uniform_real_distribution<double>(5, 500)(rng);
  r.rig.set_platform_from_world(Rigid3(random_rotation(rng), t));
  return r;
}

Eigen::Matrix4d translation_matrix(double x, double y, double z) {
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m(0, 3) = x;
  m(1, 3) = y;
  m(2, 3) = z;
  return m;
}

double max_abs_diff(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b) { return (a - b).cwiseAbs().maxCoeff(); }

// Compares the 4x4 matrices: Rigid3::is_approx measures rotation through acos, which
// cannot resolve angles below ~1e-8 rad.
bool near(const Rigid3& a, const Rigid3& b, double tol = kTol) { return max_abs_diff(a.matrix(), b.matrix()) <= tol; }

TEST(Rig, SensorFromWorldIsEquation4Product) {
  std::mt19937_64 rng(11);
  for (int n = 0; n < kRigs; ++n) {
    const RandomRig r = random_rig(rng, RigMode::constrained);
    const Rigid3& pw = r.rig.platform_from_world();
    Eigen::Matrix4d rotation = Eigen::Matrix4d::Identity();
    rotation.topLeftCorner<3, 3>() = pw.rotation.toRotationMatrix();
    for (std::size_t a = 0; a < 3; ++a) {
      // M_{W,A} = T_{W,A} T_W R_W, written out as the paper's 4x4 matrices.
      const Eigen::Matrix4d expected =
          translation_matrix(r.mounts[a].translation.x(), r.mounts[a].translation.y(), 0) *
          translation_matrix(pw.translation.x(), pw.translation.y(), pw.translation.z()) * rotation;
      ASSERT_LT(max_abs_diff(r.rig.sensor_from_world(a).matrix(), expected), kTol) << "rig " << n << " sensor " << a;
    }
  }
}

void expect_equation7(const Rig& rig, int n) {
  // All six: M_{W,B} = M_{A,B} M_{W,A} for every ordered pair A != B of {C, F, L}.
  int checked = 0;
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t b = 0; b < 3; ++b) {
      if (a == b) continue;
      const Eigen::Matrix4d composed = rig.sensor_from_sensor(b, a).matrix() * rig.sensor_from_world(a).matrix();
      ASSERT_LT(max_abs_diff(composed, rig.sensor_from_world(b).matrix()), kTol) << "rig " << n << " " << a << "->" << b;
      ++checked;
    }
  ASSERT_EQ(checked, 6);
}

TEST(Rig, Equation7CompositionsAgreeConstrained) {
  std::mt19937_64 rng(12);
  for (int n = 0; n < kRigs; ++n) expect_equation7(random_rig(rng, RigMode::constrained).rig, n);
}

TEST(Rig, Equation7CompositionsAgreeFull) {
  std::mt19937_64 rng(13);
  for (int n = 0; n < kRigs; ++n) expect_equation7(random_rig(rng, RigMode::full).rig, n);
}

TEST(Rig, ConstrainedSensorToSensorIsEquation6Translation) {
  std::mt19937_64 rng(14);
  for (int n = 0; n < kRigs; ++n) {
    const RandomRig r = random_rig(rng, RigMode::constrained);
    for (std::size_t a = 0; a < 3; ++a)
      for (std::size_t b = 0; b < 3; ++b) {
        // Eq 6: T_{A,B} = T_{W,A} - T_{W,B}; as a map it carries points from B's frame
        // into A's, i.e. the rig's sensor_from_sensor(a, b) (a_from_b).
        const Rigid3 a_from_b = r.rig.sensor_from_sensor(a, b);
        EXPECT_EQ(a_from_b.rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
        EXPECT_EQ(a_from_b.translation.z(), 0.0);
        const Eigen::Vector2d expected = r.mounts[a].translation.head<2>() - r.mounts[b].translation.head<2>();
        ASSERT_LT((a_from_b.translation.head<2>() - expected).cwiseAbs().maxCoeff(), 1e-15);
      }
  }
}

void expect_round_trips(RandomRig r, int n) {
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t b = 0; b < 3; ++b)
      ASSERT_TRUE(near(r.rig.sensor_from_sensor(a, b) * r.rig.sensor_from_sensor(b, a), Rigid3::identity()))
          << "rig " << n;
  std::vector<Rigid3> before;
  for (std::size_t i = 0; i < 3; ++i) before.push_back(r.rig.sensor_from_world(i));
  const Rigid3 platform_before = r.rig.platform_from_world();
  for (std::size_t i = 0; i < 3; ++i) {
    r.rig.set_sensor_from_world(i, r.rig.sensor_from_world(i));
    ASSERT_TRUE(near(r.rig.platform_from_world(), platform_before)) << "rig " << n;
    for (std::size_t j = 0; j < 3; ++j) ASSERT_TRUE(near(r.rig.sensor_from_world(j), before[j]));
  }
}

TEST(Rig, RoundTripsChangeNothing) {
  std::mt19937_64 rng(15);
  for (int n = 0; n < kRigs; ++n) {
    expect_round_trips(random_rig(rng, RigMode::constrained), n);
    expect_round_trips(random_rig(rng, RigMode::full), n);
  }
}

void expect_coupled_update(std::mt19937_64& rng, RigMode mode, int n) {
  RandomRig r = random_rig(rng, mode);
  Rigid3 before[3][3];
  for (std::size_t a = 0; a < 3; ++a)
    for (std::size_t b = 0; b < 3; ++b) before[b][a] = r.rig.sensor_from_sensor(b, a);
  const std::size_t moved = std::uniform_int_distribution<std::size_t>(0, 2)(rng);
  const Rigid3 target(random_rotation(rng), random_vector(rng, -50, 50));
  r.rig.set_sensor_from_world(moved, target);

  ASSERT_TRUE(near(r.rig.sensor_from_world(moved), target)) << "rig " << n;
  for (std::size_t a = 0; a < 3; ++a) {
    // The mountings themselves are untouched.
    ASSERT_TRUE(near(r.rig.sensor(a).sensor_from_platform, r.mounts[a], 0));
    for (std::size_t b = 0; b < 3; ++b) ASSERT_TRUE(near(r.rig.sensor_from_sensor(b, a), before[b][a]));
  }
  for (std::size_t other = 0; other < 3; ++other) {
    // Every other sensor follows: M_{W,O} = M_{S,O} M_{W,S}, with M_{S,O} from the
    // chosen mountings (o_from_p p_from_s).
    const Rigid3 expected = r.mounts[other] * r.mounts[moved].inverse() * target;
    ASSERT_TRUE(near(r.rig.sensor_from_world(other), expected)) << "rig " << n;
    if (mode == RigMode::constrained) {
      ASSERT_LT((r.rig.sensor_from_world(other).rotation_matrix() - target.rotation_matrix()).cwiseAbs().maxCoeff(), kTol);
      ASSERT_NEAR(r.rig.sensor_from_world(other).translation.z(), target.translation.z(), kTol);
    }
  }
}

TEST(Rig, UpdateThroughOneSensorMovesTheOthersConsistently) {
  std::mt19937_64 rng(16);
  for (int n = 0; n < kRigs; ++n) {
    expect_coupled_update(rng, RigMode::constrained, n);
    expect_coupled_update(rng, RigMode::full, n);
  }
}

TEST(Rig, ConstrainedModeKeepsOffsetsAndSharesRotationAndDepth) {
  Rig rig = fort_carson_rig();
  const Rigid3 target(rotation_from_heading_pitch_roll(0.3, -0.1, 0.05), Eigen::Vector3d(1.0, -2.0, 80.0));
  rig.set_sensor_from_world(*rig.find("ladar"), target);
  // LADAR offset (0.20, 0.15), FLIR (-0.25, 0): FLIR's translation is the LADAR's
  // shifted by (-0.25 - 0.20, 0 - 0.15, 0).
  const Rigid3 flir = rig.sensor_from_world(*rig.find("flir"));
  EXPECT_NEAR(flir.translation.x(), 1.0 - 0.45, 1e-12);
  EXPECT_NEAR(flir.translation.y(), -2.0 - 0.15, 1e-12);
  EXPECT_NEAR(flir.translation.z(), 80.0, 1e-12);
  EXPECT_LT((flir.rotation_matrix() - target.rotation_matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_EQ(rig.xy_offset(*rig.find("ladar")), Eigen::Vector2d(0.20, 0.15));
  EXPECT_EQ(rig.xy_offset(*rig.find("flir")), Eigen::Vector2d(-0.25, 0.0));
}

TEST(Rig, FortCarsonRigHasTable1SensorsAndDocumentedOffsets) {
  const Rig rig = fort_carson_rig();
  ASSERT_EQ(rig.sensors().size(), 3u);
  EXPECT_EQ(rig.mode(), RigMode::constrained);
  EXPECT_EQ(rig.sensor(0).name, "color");
  EXPECT_EQ(rig.sensor(1).name, "flir");
  EXPECT_EQ(rig.sensor(2).name, "ladar");
  EXPECT_EQ(rig.find_kind(SensorKind::color), 0u);
  EXPECT_EQ(rig.find_kind(SensorKind::thermal), 1u);
  EXPECT_EQ(rig.find_kind(SensorKind::range), 2u);
  EXPECT_EQ(rig.sensor(0).pinhole(), fort_carson::color());
  EXPECT_EQ(rig.sensor(1).pinhole(), fort_carson::flir());
  EXPECT_EQ(rig.sensor(2).pinhole(), fort_carson::ladar());
  // A point on the color camera's axis 100 m out: the FLIR, 0.25 m to the right, sees
  // it 0.25 m to its left: u = 580 * (-0.25 / 100) + 127.5 = 126.05 (eq 2).
  // The LADAR, 0.2 m left and 0.15 m up, sees it right and low:
  // u = 440 * 0.2/100 + 59.5 = 60.38, v = 400 * 0.15/100 + 11.5 = 12.1.
  const Eigen::Vector3d p_in_color(0, 0, 100);
  const Eigen::Vector3d p_in_flir = rig.sensor_from_sensor(1, 0) * p_in_color;
  const Eigen::Vector3d p_in_ladar = rig.sensor_from_sensor(2, 0) * p_in_color;
  EXPECT_NEAR(project(fort_carson::flir(), p_in_flir)->x(), 126.05, 1e-9);
  EXPECT_NEAR(project(fort_carson::flir(), p_in_flir)->y(), 127.5, 1e-9);
  EXPECT_NEAR(project(fort_carson::ladar(), p_in_ladar)->x(), 60.38, 1e-9);
  EXPECT_NEAR(project(fort_carson::ladar(), p_in_ladar)->y(), 12.1, 1e-9);
}

TEST(Rig, FindByNameAndKind) {
  Rig rig;
  EXPECT_FALSE(rig.find("color"));
  EXPECT_FALSE(rig.find_kind(SensorKind::range));
  rig.add_sensor({"a", SensorKind::thermal, fort_carson::flir(), {}});
  rig.add_sensor({"b", SensorKind::thermal, fort_carson::flir(), {}});
  EXPECT_EQ(rig.find("b"), 1u);
  EXPECT_EQ(rig.find_kind(SensorKind::thermal), 0u);
  EXPECT_FALSE(rig.find("c"));
  EXPECT_THROW(rig.sensor(2), std::out_of_range);
}

TEST(Rig, KindAndModeNamesRoundTrip) {
  for (SensorKind k : {SensorKind::color, SensorKind::thermal, SensorKind::range})
    EXPECT_EQ(sensor_kind_from_string(to_string(k)), k);
  for (RigMode m : {RigMode::constrained, RigMode::full}) EXPECT_EQ(rig_mode_from_string(to_string(m)), m);
  EXPECT_STREQ(to_string(SensorKind::thermal), "thermal");
  EXPECT_STREQ(to_string(RigMode::full), "full");
  EXPECT_FALSE(sensor_kind_from_string("flir"));
  EXPECT_FALSE(sensor_kind_from_string("Color"));
  EXPECT_FALSE(rig_mode_from_string(""));
}

TEST(Rig, RejectsBadInput) {
  Rig rig = fort_carson_rig();
  InputError e = catch_input_error([&] { rig.add_sensor({"flir", SensorKind::thermal, fort_carson::flir(), {}}); });
  EXPECT_EQ(e.file(), "<rig>");
  EXPECT_EQ(e.key(), "flir");
  EXPECT_NE(e.problem().find("duplicate"), std::string::npos);

  const Rigid3 rotated(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY())), Eigen::Vector3d::Zero());
  e = catch_input_error([&] { rig.add_sensor({"tilted", SensorKind::color, fort_carson::color(), rotated}); });
  EXPECT_EQ(e.key(), "tilted.sensor_from_platform");
  EXPECT_THROW(rig.add_sensor({"ahead", SensorKind::color, fort_carson::color(), Rigid3::from_translation({0, 0, 0.1})}),
               InputError);
  EXPECT_THROW(rig.set_sensor_from_platform(0, rotated), InputError);

  Pinhole bad = fort_carson::color();
  bad.su = 0;
  e = catch_input_error([&] { rig.add_sensor({"bad", SensorKind::color, bad, {}}); });
  EXPECT_EQ(e.file(), "<rig>");
  EXPECT_NE(e.key().find("bad.intrinsics"), std::string::npos);
  EXPECT_THROW(rig.set_intrinsics(1, bad), InputError);
  EXPECT_THROW(rig.add_sensor({"", SensorKind::color, fort_carson::color(), {}}), InputError);
  EXPECT_EQ(rig.sensors().size(), 3u);  // nothing half-added

  const Rigid3 before = rig.platform_from_world();
  e = catch_input_error([&] { rig.set_sensor_from_world(2, Rigid3::from_translation({0, kNaN, 10})); });
  EXPECT_EQ(e.key(), "ladar.sensor_from_world");
  EXPECT_THROW(rig.set_platform_from_world(Rigid3::from_translation({kNaN, 0, 0})), InputError);
  EXPECT_THROW(rig.set_xy_offset(1, {kNaN, 0}), InputError);
  EXPECT_TRUE(near(rig.platform_from_world(), before, 0));
  EXPECT_EQ(rig.xy_offset(1), Eigen::Vector2d(-0.25, 0));

  Rig full(RigMode::full);
  EXPECT_NO_THROW(full.add_sensor({"tilted", SensorKind::color, fort_carson::color(), rotated}));
  EXPECT_THROW(full.add_sensor({"nan", SensorKind::color, fort_carson::color(), Rigid3::from_translation({kNaN, 0, 0})}),
               InputError);
}

TEST(Rig, NearlyPureMountingIsStoredExact) {
  Rig rig;
  const Rigid3 almost(Eigen::Quaterniond(Eigen::AngleAxisd(1e-12, Eigen::Vector3d::UnitX())), Eigen::Vector3d(0.3, -0.1, 1e-12));
  rig.add_sensor({"a", SensorKind::color, fort_carson::color(), almost});
  EXPECT_EQ(rig.sensor(0).sensor_from_platform.rotation.coeffs(), Eigen::Quaterniond::Identity().coeffs());
  EXPECT_EQ(rig.sensor(0).sensor_from_platform.translation, Eigen::Vector3d(0.3, -0.1, 0));
}

TEST(Standoff, ModelOriginLandsOnTheOpticalAxis) {
  for (double heading : {0.0, 0.7, -2.0})
    for (double depression : {0.0, 0.1, 0.5}) {
      const Rigid3 p = standoff_platform_from_world(120.0, heading, depression);
      EXPECT_LT((p * Eigen::Vector3d::Zero() - Eigen::Vector3d(0, 0, 120)).norm(), 1e-12);
    }
}

TEST(Standoff, AxesMapAsDocumented) {
  const Rigid3 level = standoff_platform_from_world(50.0, 0.0);
  EXPECT_LT((level.rotate(Eigen::Vector3d::UnitX()) - Eigen::Vector3d(1, 0, 0)).norm(), 1e-12);   // nose -> right
  EXPECT_LT((level.rotate(Eigen::Vector3d::UnitY()) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);  // up -> up in image
  EXPECT_LT((level.rotate(Eigen::Vector3d::UnitZ()) - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);  // right side faces us
  // A point 2 m ahead of the nose projects right of the centre, 1 m above it higher up.
  EXPECT_LT((level * Eigen::Vector3d(2, 1, 0) - Eigen::Vector3d(2, -1, 50)).norm(), 1e-12);

  // Heading pi/2 turns the nose away from the sensor: model +x -> sensor +Z.
  const Rigid3 turned = standoff_platform_from_world(50.0, M_PI / 2);
  EXPECT_LT((turned.rotate(Eigen::Vector3d::UnitX()) - Eigen::Vector3d(0, 0, 1)).norm(), 1e-12);
  EXPECT_LT((turned.rotate(Eigen::Vector3d::UnitY()) - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);
}

TEST(Standoff, DepressionPutsThePlatformAboveTheModel) {
  const double d = 0.3, r = 200.0;
  const Rigid3 p = standoff_platform_from_world(r, 0.4, d);
  // World up seen from a sensor looking down by d: (0, -cos d, -sin d).
  EXPECT_LT((p.rotate(Eigen::Vector3d::UnitY()) - Eigen::Vector3d(0, -std::cos(d), -std::sin(d))).norm(), 1e-12);
  // The sensor origin in the world: r sin d above the model, r cos d away horizontally.
  const Eigen::Vector3d sensor_in_world = p.inverse().translation;
  EXPECT_NEAR(sensor_in_world.y(), r * std::sin(d), 1e-9);
  EXPECT_NEAR(std::hypot(sensor_in_world.x(), sensor_in_world.z()), r * std::cos(d), 1e-9);
}

TEST(Standoff, PitchAndRollFollowRotationFromHeadingPitchRoll) {
  const double h = 0.2, pitch = 0.15, roll = -0.1;
  const Rigid3 p = standoff_platform_from_world(80.0, h, 0.0, pitch, roll);
  const Eigen::Quaterniond model_rotation = rotation_from_heading_pitch_roll(h, pitch, roll);
  const Eigen::Vector3d probe(1.0, 2.0, -0.5);
  const Eigen::Vector3d rotated = model_rotation * probe;
  // Level mapping (x, y, z) -> (x, -y, -z), then the range along +Z.
  EXPECT_LT((p * probe - Eigen::Vector3d(rotated.x(), -rotated.y(), 80.0 - rotated.z())).norm(), 1e-12);
}

TEST(Standoff, RejectsBadArguments) {
  EXPECT_THROW(standoff_platform_from_world(0.0, 0.0), InputError);
  EXPECT_THROW(standoff_platform_from_world(-5.0, 0.0), InputError);
  EXPECT_THROW(standoff_platform_from_world(kNaN, 0.0), InputError);
  EXPECT_THROW(standoff_platform_from_world(10.0, kNaN), InputError);
  EXPECT_THROW(standoff_platform_from_world(10.0, 0.0, 0.0, std::numeric_limits<double>::infinity()), InputError);
}

}  // namespace
}  // namespace mv
