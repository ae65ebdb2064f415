// Motor scooters with the parts of He & Sun's scooter set: head, seat, body, front wheel, rear
// wheel and an optional kickstand; an optional top case adds a further topology variant.
// x to the left, y up, z forward.
#include <cmath>

#include "family_definition.h"
#include "primitives.h"

namespace cohandle::generate_internal {

namespace {

constexpr double kPi = 3.14159265358979323846;

FamilyDefinition make_scooter_family() {
  FamilyDefinition d;
  d.singular = "scooter";
  d.info.name = "scooters";
  d.info.description =
      "Motor scooters: body (deck, rear cowl, tilted leg shield), head (headlight housing and handlebar), "
      "seat, front and rear wheels, optional kickstand and top case.";
  d.info.parameters = {
      length_parameter("wheelbase", 1.3, 0.08, 1.1, 1.6, "distance between the axles"),
      coupled_parameter("deck_length", 0.55, 1.15, "length of the foot deck"),
      coupled_parameter("seat_length", 0.4, 0.85, "seat length"),
      length_parameter("front_wheel_radius", 0.2, 0.025, 0.14, 0.28, "front wheel radius"),
      coupled_parameter("rear_wheel_radius", 0.13, 0.3, "rear wheel radius; close to the front one"),
      length_parameter("wheel_width", 0.11, 0.015, 0.07, 0.16, "wheel width"),
      length_parameter("body_width", 0.36, 0.03, 0.28, 0.46, "width of the rear cowl"),
      length_parameter("deck_height", 0.32, 0.03, 0.24, 0.42, "height of the deck's top above the ground"),
      length_parameter("rear_body_height", 0.35, 0.04, 0.25, 0.48, "height of the rear cowl above the deck"),
      coupled_parameter("seat_height", 0.65, 1.0, "height of the seat's top above the ground"),
      coupled_parameter("handlebar_height", 0.85, 1.3, "height of the handlebar above the ground"),
      length_parameter("handlebar_width", 0.66, 0.05, 0.5, 0.82, "handlebar width, grip end to grip end"),
      length_parameter("steering_tilt", 22.0, 3.0, 12.0, 32.0, "tilt of the steering column from the vertical", "deg"),
      flag_parameter("has_kickstand", 0.5, "1 when the scooter has a side kickstand"),
      flag_parameter("has_top_case", 0.3, "1 when a top case sits behind the seat"),
  };
  d.info.couplings = {
      {"deck_length", "wheelbase", 0.62, 0.0, 0.04, "the deck spans most of the wheelbase"},
      {"seat_length", "wheelbase", 0.45, 0.02, 0.03, "seat length with wheelbase"},
      {"rear_wheel_radius", "front_wheel_radius", 1.0, 0.0, 0.012, "both wheels about the same size"},
      {"seat_height", "rear_body_height", 1.0, 0.46, 0.015, "the seat sits on the rear cowl"},
      {"handlebar_height", "seat_height", 0.8, 0.4, 0.03, "handlebar above the seat"},
  };
  d.info.witnesses = {
      witness("wheelbase", {"wheel-front", "wheel-back"}, {"tread", "left-cap", "right-cap"}, {Dof::Tz},
              "wheels sit at ±wheelbase/2"),
      witness("deck_length", {"body"}, {"deck-top", "deck-bottom", "deck-left", "deck-right"}, {Dof::Sz},
              "deck faces span its length"),
      // The deck's front end and the seat's ends are placed from the wheels: their z follows the
      // wheelbase more closely than the deck's or the seat's length (tests/generate/witness_table_test.cpp).
      witness("deck_length", {"body"}, {"deck-back"}, {Dof::Tz}, "the deck's back end"),
      witness("seat_length", {"seat"}, {"top", "bottom", "left", "right"}, {Dof::Sz}, "seat faces span its length"),
      witness("front_wheel_radius", {"wheel-front"}, {"tread"}, {Dof::R, Dof::Sy, Dof::Sz, Dof::Ty},
              "tread radius, extent and axle height"),
      witness("front_wheel_radius", {"wheel-front"}, {"left-cap", "right-cap"}, {Dof::Sy, Dof::Sz, Dof::Ty},
              "cap discs"),
      witness("rear_wheel_radius", {"wheel-back"}, {"tread"}, {Dof::R, Dof::Sy, Dof::Sz, Dof::Ty},
              "tread radius, extent and axle height"),
      witness("rear_wheel_radius", {"wheel-back"}, {"left-cap", "right-cap"}, {Dof::Sy, Dof::Sz, Dof::Ty},
              "cap discs"),
      witness("rear_body_height", {"body"}, {"cowl-left", "cowl-right", "cowl-front", "cowl-back"}, {Dof::Sy},
              "cowl faces span its height"),
      witness("rear_body_height", {"body"}, {"cowl-top"}, {Dof::Ty}, "the cowl top"),
      witness("seat_height", {"seat"}, {"top", "bottom", "front", "back", "left", "right"}, {Dof::Ty},
              "the seat rides at this height"),
      witness("handlebar_height", {"head"}, {"handlebar", "grip-left", "grip-right", "top"}, {Dof::Ty},
              "the handlebar and head top"),
  };

  auto& S = d.surface_names;
  add_surfaces(S, "head", {"top", "bottom", "lamp", "back", "left", "right", "handlebar", "grip-left", "grip-right"});
  add_surfaces(S, "seat", {"top", "bottom", "front", "back", "left", "right"});
  add_surfaces(
      S, "body",
      {"deck-top", "deck-bottom", "deck-front", "deck-back", "deck-left", "deck-right", "cowl-top", "cowl-bottom",
       "cowl-front", "cowl-back", "cowl-left", "cowl-right", "shield-front", "shield-back", "shield-ends"});
  add_surfaces(S, "wheel-front", {"left-cap", "right-cap", "tread"});
  add_surfaces(S, "wheel-back", {"left-cap", "right-cap", "tread"});
  add_surfaces(S, "kickstand", {"leg", "foot", "pivot"});
  add_surfaces(S, "top-case", {"top", "bottom", "front", "back", "left", "right"});

  d.build = [](const ParameterReader& p, double density, MeshAssembler& m) {
    const double wb = p["wheelbase"], bw = p["body_width"], deck_y = p["deck_height"];
    const double rf = p["front_wheel_radius"], rr = p["rear_wheel_radius"], ww = p["wheel_width"];
    const double cowl_h = p["rear_body_height"], tilt = p["steering_tilt"] * kPi / 180.0;

    m.begin_part("body");
    // The deck runs from under the seat cowl to the foot of the leg shield.
    const double deck_z = wb / 2 - 0.02 - p["deck_length"] / 2;
    add_superellipsoid(m, {0, deck_y - 0.05, deck_z}, {0.32 * bw, 0.05, p["deck_length"] / 2}, 0.3, 0.35,
                       resolution(density, 8, 4), resolution(density, 28, 8),
                       {m.surface("deck-left"), m.surface("deck-right"), m.surface("deck-top"),
                        m.surface("deck-bottom"), m.surface("deck-front"), m.surface("deck-back")});
    const double cowl_z = -wb / 2 + 0.12;
    add_superellipsoid(m, {0, deck_y + cowl_h / 2 - 0.04, cowl_z}, {bw / 2, cowl_h / 2 + 0.08, 0.3 * wb}, 0.5, 0.6,
                       resolution(density, 12, 4), resolution(density, 32, 8),
                       {m.surface("cowl-left"), m.surface("cowl-right"), m.surface("cowl-top"),
                        m.surface("cowl-bottom"), m.surface("cowl-front"), m.surface("cowl-back")});
    // Leg shield: a flattened tube along the steering axis, wide at the bottom, narrow at the top.
    const Eigen::Vector3d axis_dir(0, std::cos(tilt), -std::sin(tilt));
    const Eigen::Vector3d forward(0, std::sin(tilt), std::cos(tilt));
    const Eigen::Vector3d bottom(0, rf + 0.06, wb / 2 - 0.04);
    const double column = (p["handlebar_height"] - 0.1 - bottom.y()) / axis_dir.y();
    const Eigen::Vector3d top = bottom + column * axis_dir;
    {
      const int rings_n = resolution(density, 10, 2), around = resolution(density, 24, 8);
      std::vector<Ring> rings(rings_n + 1, Ring(around));
      for (int i = 0; i <= rings_n; ++i) {
        const double t = static_cast<double>(i) / rings_n;
        const Eigen::Vector3d c = bottom + t * column * axis_dir;
        const double half_width = (1.0 - t) * 0.45 * bw + t * 0.07;
        for (int j = 0; j < around; ++j) {
          const double a = 2 * kPi * j / around;
          rings[i][j] = c + half_width * std::cos(a) * Eigen::Vector3d::UnitX() + 0.07 * std::sin(a) * forward;
        }
      }
      const int front = m.surface("shield-front"), back = m.surface("shield-back"), ends = m.surface("shield-ends");
      m.add_grid(rings, false, GridEnd::flat_cap(1), GridEnd::flat_cap(1),
                 [&](GridRegion region, int, int, const Eigen::Vector3d& c) {
                   if (region != GridRegion::Side) return ends;
                   return (c - bottom).dot(forward) >= 0 ? front : back;
                 });
    }

    m.begin_part("head");
    const Eigen::Vector3d head = top + 0.04 * axis_dir;
    add_superellipsoid(m, head, {0.12, 0.08, 0.11}, 0.5, 0.5, resolution(density, 8, 4), resolution(density, 20, 8),
                       {m.surface("left"), m.surface("right"), m.surface("top"), m.surface("bottom"), m.surface("lamp"),
                        m.surface("back")});
    {
      const double half = p["handlebar_width"] / 2;
      const Eigen::Vector3d bar = head + Eigen::Vector3d(0, 0.05, -0.06);
      add_cylinder(m, bar - Eigen::Vector3d(half, 0, 0), bar + Eigen::Vector3d(half, 0, 0), 0.018,
                   resolution(density, 12, 6), resolution(density, 6, 1), 1, m.surface("handlebar"),
                   m.surface("grip-right"), m.surface("grip-left"));
    }

    m.begin_part("seat");
    const double seat_len = p["seat_length"], seat_top = p["seat_height"];
    const double seat_z = cowl_z + 0.08;
    add_superellipsoid(m, {0, seat_top - 0.06, seat_z}, {0.15, 0.06, seat_len / 2}, 0.4, 0.7,
                       resolution(density, 10, 4), resolution(density, 28, 8),
                       {m.surface("left"), m.surface("right"), m.surface("top"), m.surface("bottom"),
                        m.surface("front"), m.surface("back")});

    for (int k = 0; k < 2; ++k) {
      const double r = k == 0 ? rf : rr, z = k == 0 ? wb / 2 : -wb / 2;
      m.begin_part(k == 0 ? "wheel-front" : "wheel-back");
      add_cylinder(m, {-ww / 2, r, z}, {ww / 2, r, z}, r, resolution(density, 24, 8), resolution(density, 1, 1),
                   resolution(density, 1, 1), m.surface("tread"), m.surface("right-cap"), m.surface("left-cap"));
    }

    if (p.flag("has_kickstand")) {
      m.begin_part("kickstand");
      add_cylinder(m, {0.1, deck_y - 0.12, -0.05 * wb}, {0.28, 0.012, -0.15 * wb}, 0.015, resolution(density, 10, 5),
                   resolution(density, 4, 1), 1, m.surface("leg"), m.surface("pivot"), m.surface("foot"));
    }
    if (p.flag("has_top_case")) {
      m.begin_part("top-case");
      add_superellipsoid(m, {0, seat_top + 0.1, seat_z - seat_len / 2 - 0.1}, {0.2, 0.16, 0.17}, 0.3, 0.3,
                         resolution(density, 8, 4), resolution(density, 24, 8),
                         {m.surface("left"), m.surface("right"), m.surface("top"), m.surface("bottom"),
                          m.surface("front"), m.surface("back")});
    }
  };
  return complete_family(std::move(d));
}

}  // namespace

const FamilyDefinition& scooter_family() {
  static const FamilyDefinition family = make_scooter_family();
  return family;
}

}  // namespace cohandle::generate_internal
