// Airliners: a lofted fuselage with an elliptic nose and an upswept tail cone, swept tapered
// wings, horizontal stabilisers, a vertical fin and 0, 2 or 4 engine nacelles under the wings.
// x to the left (port), y up, z forward (the nose).
#include <algorithm>
#include <cmath>

#include "family_definition.h"
#include "primitives.h"

namespace cohandle::generate_internal {

namespace {

constexpr double kPi = 3.14159265358979323846;
double radians(double degrees) { return degrees * kPi / 180.0; }

// Fuselage centre line and radius at t in [0, 1] from the nose to the tail.
struct FuselageProfile {
  double length, radius, nose, tail;
  double z(double t) const { return length / 2 - t * length; }
  double tail_u(double t) const { return std::max(0.0, (t - (1.0 - tail)) / tail); }
  double r(double t) const {
    if (t < nose) {
      const double u = 1.0 - t / nose;
      return radius * std::sqrt(std::max(0.0, 1.0 - u * u));
    }
    return radius * (1.0 - 0.78 * tail_u(t));
  }
  double centre_y(double t) const { return 0.55 * radius * std::pow(tail_u(t), 1.5); }
  double t_at(double z_value) const { return (length / 2 - z_value) / length; }
};

const char* const kEngines[] = {"engine-left-inner", "engine-right-inner", "engine-left-outer", "engine-right-outer"};

FamilyDefinition make_airplane_family() {
  FamilyDefinition d;
  d.singular = "airplane";
  d.info.name = "airplanes";
  d.info.description =
      "Airliners: lofted fuselage (elliptic nose, upswept tail cone), swept tapered NACA wings, horizontal "
      "stabilisers, vertical fin, and 0, 2 or 4 engine nacelles hung under the wings.";
  d.info.parameters = {
      length_parameter("fuselage_length", 38.0, 8.0, 22.0, 60.0, "fuselage length, nose to tail"),
      coupled_parameter("fuselage_radius", 1.0, 4.0, "fuselage radius"),
      length_parameter("nose_fraction", 0.12, 0.02, 0.07, 0.18, "share of the length taken by the nose", "1"),
      length_parameter("tail_fraction", 0.28, 0.03, 0.2, 0.36, "share of the length taken by the tail cone", "1"),
      coupled_parameter("wing_span", 18.0, 64.0, "wing span, tip to tip"),
      coupled_parameter("wing_root_chord", 2.5, 14.0, "wing chord at the fuselage"),
      length_parameter("wing_taper", 0.3, 0.06, 0.15, 0.6, "tip chord / root chord", "1"),
      length_parameter("wing_sweep", 27.0, 6.0, 0.0, 40.0, "leading-edge sweep angle", "deg"),
      length_parameter("wing_dihedral", 5.0, 1.5, 0.0, 9.0, "dihedral angle", "deg"),
      length_parameter("wing_position", 0.42, 0.03, 0.33, 0.5,
                       "root leading edge, as a share of the length from the nose", "1"),
      coupled_parameter("stabilizer_span", 5.0, 24.0, "horizontal stabiliser span, tip to tip"),
      coupled_parameter("stabilizer_root_chord", 1.0, 7.0, "horizontal stabiliser root chord"),
      coupled_parameter("fin_height", 2.0, 14.0, "vertical fin height above the fuselage centre line"),
      coupled_parameter("fin_root_chord", 1.2, 9.0, "vertical fin root chord"),
      count_parameter("engine_pairs", 1.0, 0.7, 0.0, 2.0, "engine pairs (0, 1 or 2: 0, 2 or 4 engines)"),
      coupled_parameter("engine_radius", 0.4, 2.0, "engine nacelle radius"),
      coupled_parameter("engine_length", 1.5, 8.0, "engine nacelle length"),
  };
  d.info.couplings = {
      {"fuselage_radius", "fuselage_length", 0.05, 0.2, 0.08, "fineness ratio: radius grows with length"},
      {"wing_span", "fuselage_length", 0.95, 1.0, 1.5, "wing span with fuselage length"},
      {"wing_root_chord", "wing_span", 0.2, 0.0, 0.4, "wing area grows with span"},
      {"stabilizer_span", "wing_span", 0.33, 0.0, 0.8, "tail volume follows the wing"},
      {"stabilizer_root_chord", "wing_root_chord", 0.45, 0.0, 0.2, "tail chord follows the wing chord"},
      {"fin_height", "stabilizer_span", 0.45, 0.5, 0.4, "fin height follows the stabiliser span"},
      {"fin_root_chord", "stabilizer_root_chord", 1.2, 0.0, 0.2, "fin chord follows the stabiliser chord"},
      {"engine_radius", "fuselage_radius", 0.45, 0.0, 0.06, "engines are sized to the fuselage"},
      {"engine_length", "engine_radius", 3.0, 0.5, 0.2, "nacelle fineness"},
  };
  const std::vector<std::string> wings = {"wing-left", "wing-right"};
  const std::vector<std::string> stabilizers = {"stabilizer-left", "stabilizer-right"};
  const std::vector<std::string> engines(std::begin(kEngines), std::end(kEngines));
  d.info.witnesses = {
      witness("fuselage_length", {"fuselage"}, {"nose", "cabin", "tail"}, {Dof::Sz}, "fuselage pieces share its length"),
      witness("fuselage_length", {"fuselage"}, {"nose", "tail", "tail-cap"}, {Dof::Tz},
              "nose and tail sit at ±length/2"),
      witness("fuselage_radius", {"fuselage"}, {"cabin"}, {Dof::R, Dof::Sx, Dof::Sy}, "the cabin tube's radius"),
      witness("fuselage_radius", {"fuselage"}, {"nose", "tail"}, {Dof::Sx, Dof::Sy}, "nose and tail taper from it"),
      witness("wing_span", wings, {"upper", "lower"}, {Dof::Sx, Dof::Tx}, "the wing spans half the span"),
      witness("wing_span", wings, {"tip"}, {Dof::Tx}, "tips at ±span/2"),
      // A swept surface's chordwise extent is mostly its sweep offset (span/2 · tan sweep): it
      // measures the chord only at the root. With the stabiliser's and the fin's fixed sweep it
      // follows their span; with the wing's sampled sweep it follows no parameter closely, and the
      // wing tip's height follows the dihedral (tests/generate/witness_table_test.cpp).
      witness("wing_root_chord", wings, {"root"}, {Dof::Sz}, "the root section's chord"),
      witness("stabilizer_span", stabilizers, {"upper", "lower"}, {Dof::Sx, Dof::Tx, Dof::Sz},
              "half the stabiliser span, and its 30° sweep offset"),
      witness("stabilizer_span", stabilizers, {"tip"}, {Dof::Tx}, "tips at ±span/2"),
      witness("stabilizer_root_chord", stabilizers, {"root"}, {Dof::Sz}, "the root section's chord"),
      witness("fin_height", {"fin"}, {"left", "right"}, {Dof::Sy, Dof::Ty, Dof::Sz}, "the fin's height, and its 38° sweep offset"),
      witness("fin_height", {"fin"}, {"tip"}, {Dof::Ty}, "the tip sits at the fin height"),
      witness("fin_root_chord", {"fin"}, {"root"}, {Dof::Sz}, "the root section's chord"),
      witness("engine_radius", engines, {"nacelle"}, {Dof::R, Dof::Sx, Dof::Sy}, "nacelle radius"),
      witness("engine_radius", engines, {"intake", "exhaust"}, {Dof::Sx, Dof::Sy}, "intake and exhaust discs"),
      witness("engine_length", engines, {"nacelle"}, {Dof::L, Dof::Sz}, "nacelle length"),
  };

  auto& S = d.surface_names;
  add_surfaces(S, "fuselage", {"nose", "cabin", "tail", "tail-cap"});
  for (const char* part : {"wing-left", "wing-right", "stabilizer-left", "stabilizer-right"}) {
    add_surfaces(S, part, {"upper", "lower", "root", "tip"});
  }
  add_surfaces(S, "fin", {"left", "right", "root", "tip"});
  for (const char* engine : kEngines) add_surfaces(S, engine, {"nacelle", "intake", "exhaust"});

  d.build = [](const ParameterReader& p, double density, MeshAssembler& m) {
    const FuselageProfile f{p["fuselage_length"], p["fuselage_radius"], p["nose_fraction"], p["tail_fraction"]};
    const int around = resolution(density, 24, 8);
    m.begin_part("fuselage");
    {
      std::vector<double> stations;
      const int nose_rings = resolution(density, 6, 3), body_rings = resolution(density, 10, 3),
                tail_rings = resolution(density, 8, 3);
      for (int k = 1; k <= nose_rings; ++k) {
        // Quadratic spacing: the nose radius changes fastest at the tip.
        const double u = static_cast<double>(k) / nose_rings;
        stations.push_back(f.nose * u * u);
      }
      const double tail_start = 1.0 - f.tail;
      for (int k = 1; k <= body_rings; ++k) stations.push_back(f.nose + (tail_start - f.nose) * k / body_rings);
      for (int k = 1; k <= tail_rings; ++k) stations.push_back(tail_start + f.tail * k / tail_rings);
      std::vector<Ring> rings;
      for (double t : stations) {
        Ring ring(around);
        for (int j = 0; j < around; ++j) {
          const double a = 2 * kPi * j / around;
          ring[j] = {f.r(t) * std::cos(a), f.centre_y(t) + 1.05 * f.r(t) * std::sin(a), f.z(t)};
        }
        rings.push_back(std::move(ring));
      }
      const int nose = m.surface("nose"), cabin = m.surface("cabin"), tail = m.surface("tail"),
                cap = m.surface("tail-cap");
      m.add_grid(rings, false, GridEnd::at_pole({0, 0, f.length / 2}), GridEnd::flat_cap(1),
                 [&](GridRegion region, int, int, const Eigen::Vector3d& c) {
                   if (region == GridRegion::Start) return nose;
                   if (region == GridRegion::Finish) return cap;
                   const double t = f.t_at(c.z());
                   return t < f.nose ? nose : t < 1.0 - f.tail ? cabin : tail;
                 });
    }

    // Wings: low-mounted, roots buried in the fuselage.
    const double span = p["wing_span"], dihedral = radians(p["wing_dihedral"]);
    const double root_x = 0.3 * f.radius, root_y = -0.45 * f.radius;
    const double root_z = f.length / 2 - p["wing_position"] * f.length;
    const double semi_span = span / 2 - root_x;
    const double root_chord = p["wing_root_chord"];
    const double sweep = semi_span * std::tan(radians(p["wing_sweep"]));
    const int chordwise = resolution(density, 8, 3), spanwise = resolution(density, 12, 2);
    for (double side : {1.0, -1.0}) {
      m.begin_part(side > 0 ? "wing-left" : "wing-right");
      SlabShape wing;
      wing.root_le = {side * root_x, root_y, root_z};
      wing.span_dir = {side * std::cos(dihedral), std::sin(dihedral), 0};
      wing.chord_dir = -Eigen::Vector3d::UnitZ();
      wing.thick_dir = {-side * std::sin(dihedral), std::cos(dihedral), 0};
      wing.span = semi_span;
      wing.root_chord = root_chord;
      wing.tip_chord = root_chord * p["wing_taper"];
      wing.sweep = sweep;
      wing.thickness = 0.13;
      add_airfoil_slab(m, wing, chordwise, spanwise,
                       {m.surface("upper"), m.surface("lower"), m.surface("root"), m.surface("tip")});
    }

    const double stab_chord = p["stabilizer_root_chord"];
    const double stab_z = -f.length / 2 + 1.15 * stab_chord;
    const double stab_t = f.t_at(stab_z);
    const double tail_y = f.centre_y(stab_t);
    const int small_chordwise = resolution(density, 6, 3), small_spanwise = resolution(density, 6, 2);
    for (double side : {1.0, -1.0}) {
      m.begin_part(side > 0 ? "stabilizer-left" : "stabilizer-right");
      SlabShape stab;
      stab.root_le = {0.0, tail_y, stab_z};
      stab.span_dir = {side, 0, 0};
      stab.chord_dir = -Eigen::Vector3d::UnitZ();
      stab.thick_dir = Eigen::Vector3d::UnitY();
      stab.span = p["stabilizer_span"] / 2;
      stab.root_chord = stab_chord;
      stab.tip_chord = 0.45 * stab_chord;
      stab.sweep = stab.span * std::tan(radians(30.0));
      stab.rise = stab.span * std::tan(radians(4.0));
      stab.thickness = 0.1;
      add_airfoil_slab(m, stab, small_chordwise, small_spanwise,
                       {m.surface("upper"), m.surface("lower"), m.surface("root"), m.surface("tip")});
    }

    m.begin_part("fin");
    {
      const double fin_chord = p["fin_root_chord"];
      const double fin_z = -f.length / 2 + 1.1 * fin_chord;
      const double fin_t = f.t_at(fin_z);
      SlabShape fin;
      fin.root_le = {0.0, f.centre_y(fin_t), fin_z};
      fin.span_dir = Eigen::Vector3d::UnitY();
      fin.chord_dir = -Eigen::Vector3d::UnitZ();
      fin.thick_dir = Eigen::Vector3d::UnitX();
      fin.span = p["fin_height"];
      fin.root_chord = fin_chord;
      fin.tip_chord = 0.4 * fin_chord;
      fin.sweep = fin.span * std::tan(radians(38.0));
      fin.thickness = 0.1;
      add_airfoil_slab(m, fin, small_chordwise, small_spanwise,
                       {m.surface("left"), m.surface("right"), m.surface("root"), m.surface("tip")});
    }

    const int pairs = std::clamp(p.count("engine_pairs"), 0, 2);
    const double er = p["engine_radius"], el = p["engine_length"];
    const int engine_around = resolution(density, 16, 6), engine_rings = resolution(density, 6, 2);
    for (int k = 0; k < 2 * pairs; ++k) {
      const double side = (k % 2 == 0) ? 1.0 : -1.0;
      const double fraction = k < 2 ? 0.34 : 0.62;
      m.begin_part(kEngines[k]);
      // Hung under the wing: the nacelle's top cuts into the wing's lower surface.
      const double x = side * (root_x + fraction * semi_span * std::cos(dihedral));
      const double y = root_y + fraction * semi_span * std::sin(dihedral) - 0.85 * er;
      const double z_front = root_z - fraction * sweep + 0.55 * el;
      std::vector<Ring> rings(engine_rings + 1, Ring(engine_around));
      for (int i = 0; i <= engine_rings; ++i) {
        const double t = static_cast<double>(i) / engine_rings;
        const double r = er * (0.88 + 0.2 * std::sin(kPi * std::min(1.0, 1.4 * t)) - 0.15 * t * t);
        for (int j = 0; j < engine_around; ++j) {
          const double a = 2 * kPi * j / engine_around;
          rings[i][j] = {x + r * std::cos(a), y + r * std::sin(a), z_front - t * el};
        }
      }
      const int nacelle = m.surface("nacelle"), intake = m.surface("intake"), exhaust = m.surface("exhaust");
      m.add_grid(rings, false, GridEnd::flat_cap(resolution(density, 1, 1)),
                 GridEnd::flat_cap(resolution(density, 1, 1)),
                 [&](GridRegion region, int, int, const Eigen::Vector3d&) {
                   return region == GridRegion::Side ? nacelle : region == GridRegion::Start ? intake : exhaust;
                 });
    }
  };
  return complete_family(std::move(d));
}

}  // namespace

const FamilyDefinition& airplane_family() {
  static const FamilyDefinition family = make_airplane_family();
  return family;
}

}  // namespace cohandle::generate_internal
