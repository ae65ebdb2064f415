// Diamond-frame bicycles: tube frame, fork, spoked wheels (torus tyre and rim, hub, spokes),
// handlebar, saddle on a seat post, crankset; optional rear rack and bottle.
// x to the left, y up, z forward.
#include <Eigen/Geometry>
#include <cmath>

#include "family_definition.h"
#include "primitives.h"

namespace cohandle::generate_internal {

namespace {

constexpr double kPi = 3.14159265358979323846;

FamilyDefinition make_bicycle_family() {
  FamilyDefinition d;
  d.singular = "bicycle";
  d.info.name = "bicycles";
  d.info.description =
      "Diamond-frame bicycles: tube frame, fork, two spoked wheels (torus tyre and rim, hub, spokes), handlebar, "
      "saddle on a seat post, crankset with pedals, optional rear rack and bottle.";
  d.info.parameters = {
      length_parameter("frame_size", 0.54, 0.04, 0.44, 0.64, "seat tube length (bottom bracket to top tube)"),
      coupled_parameter("top_tube_length", 0.45, 0.7, "top tube length"),
      coupled_parameter("seatpost_length", 0.1, 0.4, "exposed seat post; smaller frames need longer posts"),
      length_parameter("wheel_radius", 0.34, 0.012, 0.3, 0.37, "outer wheel radius"),
      length_parameter("tyre_width", 0.035, 0.008, 0.02, 0.06, "tyre cross-section diameter"),
      length_parameter("chainstay_length", 0.43, 0.015, 0.39, 0.48, "bottom bracket to rear axle"),
      length_parameter("head_angle", 72.0, 1.2, 68.0, 75.0, "head tube angle from the horizontal", "deg"),
      length_parameter("seat_angle", 73.0, 1.2, 70.0, 76.0, "seat tube angle from the horizontal", "deg"),
      length_parameter("tube_radius", 0.016, 0.003, 0.01, 0.025, "main tube radius"),
      length_parameter("handlebar_width", 0.5, 0.05, 0.38, 0.7, "handlebar width"),
      length_parameter("stem_height", 0.08, 0.02, 0.03, 0.15, "handlebar rise above the head tube"),
      length_parameter("crank_length", 0.17, 0.005, 0.155, 0.18, "crank arm length"),
      count_parameter("spoke_count", 32.0, 3.0, 20.0, 40.0, "spokes per wheel"),
      flag_parameter("has_rack", 0.35, "1 when a rear rack is fitted"),
      flag_parameter("has_bottle", 0.5, "1 when a bottle sits on the down tube"),
  };
  d.info.couplings = {
      {"top_tube_length", "frame_size", 0.6, 0.23, 0.012, "top tube grows with frame size"},
      {"seatpost_length", "frame_size", -0.5, 0.5, 0.02, "saddle height is set by the rider, not the frame"},
  };
  d.info.witnesses = {
      witness("frame_size", {"frame"}, {"seat-tube"}, {Dof::L, Dof::Sy}, "the seat tube is the frame size"),
      witness("frame_size", {"frame"}, {"top-tube"}, {Dof::Ty}, "the top tube sits on the seat tube"),
      witness("top_tube_length", {"frame"}, {"top-tube"}, {Dof::L, Dof::Sz}, "the top tube's length"),
      witness("seatpost_length", {"saddle"}, {"post"}, {Dof::L, Dof::Sy}, "the exposed post"),
  };

  auto& S = d.surface_names;
  add_surfaces(S, "frame",
               {"top-tube", "down-tube", "seat-tube", "head-tube", "chainstay-left", "chainstay-right", "seatstay-left",
                "seatstay-right", "bottom-bracket"});
  add_surfaces(S, "fork", {"blade-left", "blade-right", "crown"});
  add_surfaces(S, "wheel-front", {"tyre", "rim", "hub", "spokes"});
  add_surfaces(S, "wheel-back", {"tyre", "rim", "hub", "spokes"});
  add_surfaces(S, "handlebar", {"stem", "bar", "grip-left", "grip-right"});
  add_surfaces(S, "saddle", {"post", "top", "bottom", "nose", "back", "left", "right"});
  add_surfaces(S, "crankset", {"chainring", "arm-left", "arm-right", "pedal-left", "pedal-right"});
  add_surfaces(S, "rack", {"platform", "strut-left", "strut-right"});
  add_surfaces(S, "bottle", {"side", "cap", "base"});

  d.build = [](const ParameterReader& p, double density, MeshAssembler& m) {
    using V3 = Eigen::Vector3d;
    const double R = p["wheel_radius"], tr = p["tube_radius"], fs = p["frame_size"];
    const double seat_angle = p["seat_angle"] * kPi / 180.0, head_angle = p["head_angle"] * kPi / 180.0;
    const V3 bb(0, R - 0.07, 0);
    const V3 rear_axle(0, R, -std::sqrt(std::pow(p["chainstay_length"], 2) - 0.07 * 0.07));
    const V3 seat_dir(0, std::sin(seat_angle), -std::cos(seat_angle));
    const V3 seat_top = bb + fs * seat_dir;
    const V3 head_top = seat_top + V3(0, 0, p["top_tube_length"]);
    const V3 head_down(0, -std::sin(head_angle), std::cos(head_angle));
    const V3 head_bottom = head_top + (0.1 + 0.5 * (fs - 0.44)) * head_down;
    const V3 front_axle = head_bottom + ((head_bottom.y() - R) / std::sin(head_angle)) * head_down;

    const int around = resolution(density, 10, 5);
    const int along = resolution(density, 1, 1);
    auto tube = [&](const V3& a, const V3& b, double radius, const std::string& tag) {
      const int id = m.surface(tag);
      add_cylinder(m, a, b, radius, around, along, 0, id, id, id);
    };

    m.begin_part("frame");
    tube(seat_top + 0.02 * seat_dir - V3(0, 0, 0.01), head_top + V3(0, 0, 0.01), tr, "top-tube");
    tube(bb, head_bottom + 0.02 * head_down, 1.2 * tr, "down-tube");
    tube(bb, seat_top + 0.03 * seat_dir, tr, "seat-tube");
    tube(head_top - 0.02 * head_down, head_bottom + 0.02 * head_down, 1.6 * tr, "head-tube");
    for (double side : {1.0, -1.0}) {
      const V3 hub_end = rear_axle + V3(side * 0.06, 0, 0);
      tube(bb + V3(side * 0.03, 0, -0.02), hub_end, 0.6 * tr, side > 0 ? "chainstay-left" : "chainstay-right");
      tube(seat_top - 0.03 * seat_dir + V3(side * 0.015, 0, 0), hub_end, 0.55 * tr,
           side > 0 ? "seatstay-left" : "seatstay-right");
    }
    tube(bb - V3(0.036, 0, 0), bb + V3(0.036, 0, 0), 1.7 * tr, "bottom-bracket");

    m.begin_part("fork");
    for (double side : {1.0, -1.0}) {
      add_cylinder(m, head_bottom + V3(side * 0.05, 0, 0) - 0.01 * head_down, front_axle + V3(side * 0.05, 0, 0),
                   0.6 * tr, around, along, 0, m.surface(side > 0 ? "blade-left" : "blade-right"),
                   m.surface(side > 0 ? "blade-left" : "blade-right"),
                   m.surface(side > 0 ? "blade-left" : "blade-right"));
    }
    add_superellipsoid(m, head_bottom, {0.07, 0.02, 0.025}, 0.5, 0.5, resolution(density, 4, 3),
                       resolution(density, 12, 6), AxisSurfaces::all(m.surface("crown")));

    const double tyre = p["tyre_width"];
    const int spokes = std::max(3, p.count("spoke_count"));
    for (int k = 0; k < 2; ++k) {
      const V3 axle = k == 0 ? front_axle : rear_axle;
      m.begin_part(k == 0 ? "wheel-front" : "wheel-back");
      add_torus(m, axle, V3::UnitX(), R - tyre / 2, tyre / 2, resolution(density, 28, 12), resolution(density, 8, 4),
                m.surface("tyre"));
      const double rim_r = R - tyre - 0.006;
      add_torus(m, axle, V3::UnitX(), rim_r, 0.009, resolution(density, 28, 12), resolution(density, 5, 3),
                m.surface("rim"));
      add_cylinder(m, axle - V3(0.05, 0, 0), axle + V3(0.05, 0, 0), 0.02, resolution(density, 10, 5), along, 0,
                   m.surface("hub"), m.surface("hub"), m.surface("hub"));
      // Spokes run from alternating hub flanges into the rim: disconnected, interpenetrating sub-parts.
      const int spoke = m.surface("spokes");
      for (int s = 0; s < spokes; ++s) {
        const double a = 2 * kPi * (s + 0.25 * k) / spokes;
        const V3 radial(0, std::sin(a), std::cos(a));
        const double flange = (s % 2 == 0) ? 0.03 : -0.03;
        add_cylinder(m, axle + V3(flange, 0, 0) + 0.015 * radial, axle + (rim_r + 0.004) * radial, 0.0012, 3, 1, 0,
                     spoke, spoke, spoke);
      }
    }

    m.begin_part("handlebar");
    const V3 stem_top = head_top + V3(0, p["stem_height"], 0.02);
    add_cylinder(m, head_top + 0.03 * head_down, stem_top, 0.9 * tr, around, along, 0, m.surface("stem"),
                 m.surface("stem"), m.surface("stem"));
    const V3 bar = stem_top + V3(0, 0, 0.06);
    const double half = p["handlebar_width"] / 2;
    add_cylinder(m, bar - V3(half, 0, 0), bar + V3(half, 0, 0), 0.012, around, resolution(density, 4, 1), 0,
                 m.surface("bar"), m.surface("bar"), m.surface("bar"));
    for (double side : {1.0, -1.0}) {
      const int id = m.surface(side > 0 ? "grip-left" : "grip-right");
      add_cylinder(m, bar + V3(side * (half - 0.11), 0, 0), bar + V3(side * (half + 0.005), 0, 0), 0.017, around, along,
                   1, id, id, id);
    }

    m.begin_part("saddle");
    const V3 post_top = seat_top + p["seatpost_length"] * seat_dir;
    add_cylinder(m, seat_top - 0.05 * seat_dir, post_top, 0.8 * tr, around, along, 0, m.surface("post"),
                 m.surface("post"), m.surface("post"));
    add_superellipsoid(m, post_top + V3(0, 0.025, 0.02), {0.07, 0.03, 0.13}, 0.5, 0.8, resolution(density, 6, 4),
                       resolution(density, 20, 8),
                       {m.surface("left"), m.surface("right"), m.surface("top"), m.surface("bottom"), m.surface("nose"),
                        m.surface("back")});

    m.begin_part("crankset");
    {
      const int ring = m.surface("chainring");
      add_cylinder(m, bb - V3(0.065, 0, 0), bb - V3(0.058, 0, 0), 0.1, resolution(density, 28, 12), along,
                   resolution(density, 1, 1), ring, ring, ring);
      const double crank = p["crank_length"];
      const V3 arm_dir(0, -std::sin(kPi / 3), std::cos(kPi / 3));
      for (double side : {1.0, -1.0}) {
        const V3 root = bb + V3(side * 0.075, 0, 0);
        const V3 end = root + side * crank * arm_dir;
        const int arm = m.surface(side > 0 ? "arm-left" : "arm-right");
        add_cylinder(m, root, end, 0.011, around, along, 0, arm, arm, arm);
        add_superellipsoid(m, end + V3(side * 0.05, 0, 0), {0.045, 0.012, 0.035}, 0.3, 0.3, resolution(density, 4, 3),
                           resolution(density, 12, 6),
                           AxisSurfaces::all(m.surface(side > 0 ? "pedal-left" : "pedal-right")));
      }
    }

    if (p.flag("has_rack")) {
      m.begin_part("rack");
      const V3 platform = rear_axle + V3(0, R + 0.07, 0.02);
      add_superellipsoid(m, platform, {0.065, 0.008, 0.2}, 0.2, 0.2, resolution(density, 4, 3),
                         resolution(density, 16, 8), AxisSurfaces::all(m.surface("platform")));
      for (double side : {1.0, -1.0}) {
        const int id = m.surface(side > 0 ? "strut-left" : "strut-right");
        add_cylinder(m, platform + V3(side * 0.06, 0, -0.15), rear_axle + V3(side * 0.07, 0, 0), 0.005, around, along,
                     0, id, id, id);
      }
    }
    if (p.flag("has_bottle")) {
      m.begin_part("bottle");
      const V3 down = (head_bottom - bb).normalized();
      const V3 lift = V3::UnitX().cross(down).normalized();
      const V3 base = bb + 0.18 * (head_bottom - bb) + (1.2 * tr + 0.033) * (lift.y() > 0 ? lift : V3(-lift));
      add_cylinder(m, base, base + 0.2 * down, 0.035, resolution(density, 16, 6), resolution(density, 2, 1), 1,
                   m.surface("side"), m.surface("base"), m.surface("cap"));
    }
  };
  return complete_family(std::move(d));
}

}  // namespace

const FamilyDefinition& bicycle_family() {
  static const FamilyDefinition family = make_bicycle_family();
  return family;
}

}  // namespace cohandle::generate_internal
