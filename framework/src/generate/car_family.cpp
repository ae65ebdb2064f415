// Cars: a boxy lower body with a rounded cabin, four wheels in arched wheel housings, and an
// optional rear spoiler and roof box. Axes as in the Kenney car set: x to the left, y up, z forward.
#include <cmath>

#include "family_definition.h"
#include "primitives.h"

namespace cohandle::generate_internal {

namespace {

const char* const kCorners[] = {"front-left", "front-right", "back-left", "back-right"};

FamilyDefinition make_car_family() {
  FamilyDefinition d;
  d.singular = "car";
  d.info.name = "cars";
  d.info.description =
      "Passenger cars: lower body and cabin (superellipsoids), four wheels (cylinders) in arched wheel "
      "housings, optional rear spoiler (airfoil on two struts) and roof box.";
  auto& P = d.info.parameters;
  P = {
      length_parameter("length", 4.4, 0.35, 3.6, 5.4, "overall body length"),
      coupled_parameter("width", 1.5, 2.1, "body width; longer cars are wider"),
      coupled_parameter("wheelbase", 2.0, 3.4, "distance between the front and back axles"),
      coupled_parameter("cabin_length", 1.4, 3.4, "length of the cabin (greenhouse) on top of the lower body"),
      length_parameter("lower_height", 0.65, 0.06, 0.5, 0.85, "height of the lower body"),
      length_parameter("cabin_height", 0.5, 0.06, 0.35, 0.7, "height of the cabin above the lower body"),
      length_parameter("ground_clearance", 0.17, 0.03, 0.1, 0.3, "height of the lower body's underside"),
      length_parameter("body_roundness", 0.35, 0.08, 0.15, 0.6,
                       "superellipsoid exponent of the lower body (small = boxy, 1 = ellipsoid)", "1"),
      length_parameter("wheel_radius", 0.33, 0.03, 0.26, 0.42, "wheel radius"),
      coupled_parameter("housing_radius", 0.29, 0.49, "inner radius of the wheel-housing arch"),
      length_parameter("wheel_width", 0.22, 0.03, 0.15, 0.32, "wheel width (tread length along the axle)"),
      coupled_parameter("housing_width", 0.2, 0.45, "width of the wheel-housing arch along the axle"),
      flag_parameter("has_spoiler", 0.4, "1 when the car has a rear spoiler"),
      length_parameter("spoiler_height", 0.18, 0.04, 0.08, 0.3, "height of the spoiler wing above the body"),
      length_parameter("spoiler_chord", 0.3, 0.05, 0.18, 0.45, "chord of the spoiler wing"),
      flag_parameter("has_roof_box", 0.3, "1 when the car carries a roof box"),
      coupled_parameter("roof_box_length", 0.6, 2.2, "length of the roof box"),
      length_parameter("roof_box_height", 0.3, 0.05, 0.18, 0.45, "height of the roof box"),
  };
  d.info.couplings = {
      {"width", "length", 0.25, 0.7, 0.04, "car length correlated with width"},
      {"wheelbase", "length", 0.6, 0.0, 0.05, "axles sit near the body ends"},
      {"cabin_length", "length", 0.55, 0.0, 0.08, "the cabin takes a fixed share of the length"},
      {"housing_radius", "wheel_radius", 1.15, 0.0, 0.005, "wheel-housing radius ≈ 1.15 × wheel radius"},
      {"housing_width", "wheel_width", 1.2, 0.04, 0.01, "the housing covers the wheel with a margin"},
      {"roof_box_length", "cabin_length", 0.6, 0.0, 0.05, "roof boxes are sized to the roof"},
  };

  // Where each coupled parameter shows; wheels and housings sit on the axles (y = wheel radius).
  std::vector<std::string> wheels, housings;
  for (const char* corner : kCorners) {
    wheels.push_back(std::string("wheel-") + corner);
    housings.push_back(std::string("housing-") + corner);
  }
  d.info.witnesses = {
      witness("length", {"body"}, {"front", "rear"}, {Dof::Tz}, "the body ends sit at ±length/2"),
      witness("length", {"body"}, {"deck", "underside", "left", "right"}, {Dof::Sz}, "lower-body faces span the length"),
      witness("width", {"body"}, {"left", "right"}, {Dof::Tx}, "the body sides sit at ±width/2"),
      witness("width", {"body"}, {"deck", "underside", "front", "rear"}, {Dof::Sx}, "lower-body faces span the width"),
      witness("width", wheels, {"tread", "outer-cap", "inner-cap"}, {Dof::Tx}, "wheels stand at the body sides"),
      witness("wheelbase", wheels, {"tread", "outer-cap", "inner-cap"}, {Dof::Tz}, "wheels sit on the axles"),
      witness("wheelbase", housings, {"inner", "outer", "outer-side", "inner-side", "ends"}, {Dof::Tz},
              "housings sit over the axles"),
      witness("cabin_length", {"body"}, {"roof", "window-left", "window-right"}, {Dof::Sz},
              "cabin faces span the cabin length"),
      witness("cabin_length", {"body"}, {"windshield", "rear-window"}, {Dof::Tz},
              "the cabin ends sit at ±cabin_length/2"),
      witness("wheel_radius", wheels, {"tread"}, {Dof::R, Dof::Sy, Dof::Sz, Dof::Ty},
              "tread radius, its extent (2 r) and the axle height (r)"),
      witness("wheel_radius", wheels, {"outer-cap", "inner-cap"}, {Dof::Sy, Dof::Sz, Dof::Ty},
              "caps are discs of the wheel radius at axle height"),
      witness("wheel_radius", housings, {"inner", "outer"}, {Dof::Ty}, "housings are centred on the axle"),
      witness("housing_radius", housings, {"inner", "outer"}, {Dof::R, Dof::Sy, Dof::Sz},
              "the arch's radius and extent"),
      witness("housing_radius", housings, {"outer-side", "inner-side"}, {Dof::Sy, Dof::Sz},
              "the arch's side faces span its radius"),
      witness("wheel_width", wheels, {"tread"}, {Dof::L, Dof::Sx}, "tread length along the axle"),
      witness("housing_width", housings, {"inner", "outer"}, {Dof::L, Dof::Sx}, "arch length along the axle"),
      witness("housing_width", housings, {"ends"}, {Dof::Sx}, "the arch ends span its width"),
      witness("roof_box_length", {"roof-box"}, {"top", "bottom", "left", "right"}, {Dof::Sz},
              "roof-box faces span its length"),
      witness("roof_box_length", {"roof-box"}, {"front", "back"}, {Dof::Tz}, "the box ends sit at ±length/2"),
  };

  auto& S = d.surface_names;
  add_surfaces(S, "body",
               {"deck", "underside", "front", "rear", "left", "right", "roof", "windshield", "rear-window",
                "window-left", "window-right", "cabin-floor"});
  for (const char* corner : kCorners)
    add_surfaces(S, std::string("wheel-") + corner, {"outer-cap", "inner-cap", "tread"});
  for (const char* corner : kCorners) {
    add_surfaces(S, std::string("housing-") + corner, {"inner", "outer", "outer-side", "inner-side", "ends"});
  }
  add_surfaces(S, "spoiler",
               {"wing-upper", "wing-lower", "wing-tip-right", "wing-tip-left", "strut-left", "strut-right"});
  add_surfaces(S, "roof-box", {"top", "bottom", "front", "back", "left", "right"});

  d.build = [](const ParameterReader& p, double density, MeshAssembler& m) {
    const double L = p["length"], W = p["width"], clearance = p["ground_clearance"];
    const double lower_h = p["lower_height"], cabin_h = p["cabin_height"];
    const double deck_y = clearance + lower_h;

    m.begin_part("body");
    add_superellipsoid(m, {0, clearance + lower_h / 2, 0}, {W / 2, lower_h / 2, L / 2}, p["body_roundness"],
                       p["body_roundness"], resolution(density, 14, 4), resolution(density, 36, 8),
                       {m.surface("left"), m.surface("right"), m.surface("deck"), m.surface("underside"),
                        m.surface("front"), m.surface("rear")});
    // The cabin sinks into the lower body; its floor is hidden inside (interpenetrating parts).
    const double sink = 0.05;
    const double cabin_z = -0.05 * L;
    add_superellipsoid(m, {0, deck_y - sink, cabin_z}, {0.42 * W, cabin_h + sink, p["cabin_length"] / 2}, 0.6, 0.5,
                       resolution(density, 10, 4), resolution(density, 28, 8),
                       {m.surface("window-left"), m.surface("window-right"), m.surface("roof"),
                        m.surface("cabin-floor"), m.surface("windshield"), m.surface("rear-window")});

    const double r = p["wheel_radius"], ww = p["wheel_width"];
    const double hr = p["housing_radius"], hw = p["housing_width"];
    const double half_base = p["wheelbase"] / 2;
    for (int k = 0; k < 4; ++k) {
      const double side = (k % 2 == 0) ? 1.0 : -1.0;  // left = +x
      const double z = k < 2 ? half_base : -half_base;
      // The tread stands slightly proud of the body side, as on real cars.
      const double x_outer = side * (W / 2 + 0.02);
      const double x_inner = side * (W / 2 + 0.02 - ww);
      m.begin_part(std::string("wheel-") + kCorners[k]);
      add_cylinder(m, {x_inner, r, z}, {x_outer, r, z}, r, resolution(density, 20, 6), resolution(density, 1, 1),
                   resolution(density, 1, 1), m.surface("tread"), m.surface("inner-cap"), m.surface("outer-cap"));
      // The arch straddles the body side, so it cuts into the body and stands out of it.
      m.begin_part(std::string("housing-") + kCorners[k]);
      const double a = side * (W / 2 - 0.75 * hw), b = side * (W / 2 + 0.25 * hw);
      const int inner_side = m.surface("inner-side"), outer_side = m.surface("outer-side");
      add_arch(m, {0, r, z}, hr, hr + 0.05, std::min(a, b), std::max(a, b), resolution(density, 12, 4), 1,
               resolution(density, 2, 1),
               {m.surface("inner"), m.surface("outer"), side > 0 ? inner_side : outer_side,
                side > 0 ? outer_side : inner_side, m.surface("ends")});
    }

    if (p.flag("has_spoiler")) {
      m.begin_part("spoiler");
      const double chord = p["spoiler_chord"], h = p["spoiler_height"];
      const double z_le = -L / 2 + chord + 0.05;
      SlabShape wing;
      wing.root_le = {-0.45 * W, deck_y + h, z_le};
      wing.span_dir = Eigen::Vector3d::UnitX();
      wing.chord_dir = -Eigen::Vector3d::UnitZ();
      wing.thick_dir = Eigen::Vector3d::UnitY();
      wing.span = 0.9 * W;
      wing.root_chord = wing.tip_chord = chord;
      wing.thickness = 0.12;
      add_airfoil_slab(
          m, wing, resolution(density, 8, 3), resolution(density, 10, 2),
          {m.surface("wing-upper"), m.surface("wing-lower"), m.surface("wing-tip-right"), m.surface("wing-tip-left")});
      for (double side : {1.0, -1.0}) {
        const int id = m.surface(side > 0 ? "strut-left" : "strut-right");
        add_superellipsoid(m, {side * 0.3 * W, deck_y + h / 2 - 0.04, z_le - 0.5 * chord},
                           {0.02, h / 2 + 0.06, 0.3 * chord}, 0.3, 0.3, resolution(density, 4, 3),
                           resolution(density, 8, 6), AxisSurfaces::all(id));
      }
    }
    if (p.flag("has_roof_box")) {
      m.begin_part("roof-box");
      const double h = p["roof_box_height"];
      add_superellipsoid(m, {0, deck_y + cabin_h + h / 2 - 0.03, cabin_z}, {0.3 * W, h / 2, p["roof_box_length"] / 2},
                         0.3, 0.3, resolution(density, 6, 4), resolution(density, 16, 8),
                         {m.surface("left"), m.surface("right"), m.surface("top"), m.surface("bottom"),
                          m.surface("front"), m.surface("back")});
    }
  };
  return complete_family(std::move(d));
}

}  // namespace

const FamilyDefinition& car_family() {
  static const FamilyDefinition family = make_car_family();
  return family;
}

}  // namespace cohandle::generate_internal
