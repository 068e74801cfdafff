#include "catalogue.h"

#include "beam/corotational_beam.h"
#include "buoyancy/buoyancy.h"
#include "gravity/gravity.h"
#include "hydrodynamics/hydrodynamics.h"
#include "line_load/line_load.h"
#include "seabed/seabed.h"
#include "vessel/vessel_module.h"
#include "waves/waves_module.h"

namespace pipelay {

namespace {

ParameterSpec required(std::string name, ParameterKind kind, std::string doc) {
  ParameterSpec spec;
  spec.name = std::move(name);
  spec.kind = kind;
  spec.doc = std::move(doc);
  spec.required = true;
  return spec;
}

ParameterSpec optional(std::string name, ParameterKind kind, std::string doc) {
  ParameterSpec spec = required(std::move(name), kind, std::move(doc));
  spec.required = false;
  return spec;
}

ParameterSpec optionalPositive(std::string name, std::string doc) {
  ParameterSpec spec = optional(std::move(name), ParameterKind::Number, std::move(doc));
  spec.minimum = 0;
  spec.minimumExclusive = true;
  return spec;
}

ParameterSpec positive(std::string name, std::string doc) {
  ParameterSpec spec = required(std::move(name), ParameterKind::Number, std::move(doc));
  spec.minimum = 0;
  spec.minimumExclusive = true;
  return spec;
}

ParameterSpec coefficient(std::string name, std::string doc) {
  ParameterSpec spec = optional(std::move(name), ParameterKind::Number, std::move(doc));
  spec.minimum = 0;
  spec.defaultValue = 0.0;
  return spec;
}

ParameterSpec number(std::string name, double byDefault, double minimum, std::string doc) {
  ParameterSpec spec = optional(std::move(name), ParameterKind::Number, std::move(doc));
  spec.minimum = minimum;
  spec.defaultValue = byDefault;
  return spec;
}

ParameterSpec choice(std::string name, std::vector<std::string> choices, std::string doc) {
  ParameterSpec spec = required(std::move(name), ParameterKind::String, std::move(doc));
  spec.choices = std::move(choices);
  return spec;
}

ParameterSpec choice(std::string name, std::vector<std::string> choices, std::string byDefault,
                     std::string doc) {
  ParameterSpec spec = choice(std::move(name), std::move(choices), std::move(doc));
  spec.required = false;
  spec.defaultValue = std::move(byDefault);
  return spec;
}

ParameterSpec flag(std::string name, bool byDefault, std::string doc) {
  ParameterSpec spec = optional(std::move(name), ParameterKind::Boolean, std::move(doc));
  spec.defaultValue = byDefault;
  return spec;
}

}  // namespace

const std::vector<ModuleInfo>& moduleCatalogue() {
  static const std::vector<ModuleInfo> catalogue = {
      {"beam",
       "Corotational beam elements after Crisfield: axial, bending and torsional stiffness of every "
       "line.",
       {},
       {},
       [](const ModuleParameters&, const Model&, const Environment&) {
         return std::unique_ptr<PhysicsModule>(new CorotationalBeam());
       }},
      {"gravity",
       "Weight of the pipe wall: a uniform line load -m g k with its equivalent nodal moments.",
       {},
       {"gravity"},
       [](const ModuleParameters&, const Model&, const Environment&) {
         return std::unique_ptr<PhysicsModule>(new Gravity());
       }},
      {"line_load",
       "A uniform load per unit length in global axes on every element of the named lines (all lines "
       "when none are named), with its equivalent nodal moments.",
       {required("q", ParameterKind::Vector3, "load per unit length [qx, qy, qz], N/m"),
        optional("lines", ParameterKind::StringList, "lines that carry the load (default: all)")},
       {},
       [](const ModuleParameters& p, const Model& model, const Environment&) {
         return std::unique_ptr<PhysicsModule>(new LineLoad(p, model));
       }},
      {"waves",
       "The sea state: a regular Airy wave, or an irregular sea from a Pierson-Moskowitz (hs, tz) "
       "or JONSWAP (hs, tp, gamma) spectrum, with seeded, reproducible phases. Moves the water "
       "for hydrodynamics and the surface for buoyancy.",
       {choice("type", {"regular", "pierson_moskowitz", "jonswap"}, "kind of sea"),
        number("direction", 0.0, -360, "direction the waves travel, deg from +x"),
        optional("height", ParameterKind::Number, "regular: wave height H (crest to trough), m"),
        optional("period", ParameterKind::Number, "regular: period T, s"),
        number("phase", 0.0, -360, "regular: phase, deg"),
        optional("hs", ParameterKind::Number, "irregular: significant wave height, m"),
        optional("tz", ParameterKind::Number, "pierson_moskowitz: mean zero-crossing period, s"),
        optional("tp", ParameterKind::Number, "jonswap: peak period, s"),
        number("gamma", 3.3, 1, "jonswap: peak enhancement"),
        number("components", 200, 1, "irregular: number of wave components"),
        number("seed", 1, 0, "irregular: seed of the random phases (same seed, same sea)"),
        optional("omega_min", ParameterKind::Number, "irregular: lowest frequency, rad/s"),
        optional("omega_max", ParameterKind::Number, "irregular: highest frequency, rad/s"),
        flag("random_frequencies", true,
             "irregular: each component at a random frequency in its band (false: band centres)"),
        flag("finite_depth", false, "use environment.water_depth (false: deep water, the paper)"),
        number("ramp", 0.0, 0,
               "ramp the sea and the vessel's wave motion in over this many seconds from t = 0 "
               "(smooth cosine; 0: start at full height)"),
        choice("kinematics", {"per_step", "exact"}, "per_step",
               "how hydrodynamics and buoyancy evaluate the sea in a time step: once per step, "
               "then to first order in each point's motion (per_step), or at every Newton iterate "
               "(exact; the dynamic J-lay's 100 components at 21 nodes: 2-3 times the evaluation "
               "time, 1.5-2 times the whole run)")},
       {"gravity", "surface_level", "water_depth"},
       [](const ModuleParameters& p, const Model&, const Environment& environment) {
         return std::unique_ptr<PhysicsModule>(new Waves(p, environment));
       }},
      {"vessel",
       "The lay vessel's motion in the waves from RAOs (a CSV table, or a box hull's closed-form "
       "RAOs); boundary conditions with `follow_vessel: true` move with its hang-off point.",
       {required("reference", ParameterKind::Vector3, "reference point (centre of motion) at t = 0, m"),
        number("heading", 0.0, -360, "heading of the vessel's x axis, deg from +x"),
        number("speed", 0.0, 0, "steady forward speed, m/s"),
        optional("hang_off", ParameterKind::Vector3, "hang-off offset in vessel axes, m (default 0)"),
        optional("rao_file", ParameterKind::File,
                 "RAO table (CSV, see vessel_motion.h), relative to the scene's folder"),
        optional("length", ParameterKind::Number, "box hull length, m"),
        optional("beam", ParameterKind::Number, "box hull beam, m"),
        optional("draught", ParameterKind::Number, "box hull draught, m"),
        number("kg", 0.0, 0, "box hull: centre of gravity above the keel, m"),
        number("roll_damping", 0.1, 0, "box hull: roll damping, fraction of critical")},
       {},
       [](const ModuleParameters& p, const Model&, const Environment& environment) {
         return std::unique_ptr<PhysicsModule>(new Vessel(p, environment));
       }},
      {"buoyancy",
       "Water pressure on the pipe (Yazdchi, with de Vries' buoyancy moments and area-mismatch "
       "force): exact Archimedes for any shape when fully submerged; elements crossing the "
       "surface get their wet part.",
       {flag("moments", true, "the paper's buoyancy moments bm1, bm2 (formulation.md (26)-(27))"),
        flag("area_mismatch", true, "the paper's area-mismatch force F_b4 (formulation.md (33))"),
        flag("capped_ends", true,
             "pressure on closed pipe ends F_b3 (false: open ends; then a submerged line no longer "
             "gets exactly Archimedes' force)"),
        choice("model", {"pressure", "effective_tension"}, "pressure",
               "pressure: the paper's pressure integration (the beam's axial force is the wall "
               "tension); effective_tension: Archimedes' force as a vertical load per element "
               "(the beam's axial force is the effective tension; conservative, and exact at "
               "joints of sections; area_mismatch and capped_ends do not apply)")},
       {"gravity", "water_density", "surface_level"},
       [](const ModuleParameters& p, const Model& model, const Environment&) {
         return std::unique_ptr<PhysicsModule>(new Buoyancy(p, model));
       }},
      {"seabed",
       "Penalty contact of the pipe's outer surface with the seabed at the nodes, with Coulomb "
       "friction along and across the pipe; flat (environment.water_depth), a plane, or a depth "
       "profile.",
       {positive("penalty", "contact stiffness per node, N/m (the paper's 1e8)"),
        coefficient("axial_friction", "Coulomb coefficient along the pipe (the paper: 0)"),
        coefficient("lateral_friction", "Coulomb coefficient across the pipe"),
        optionalPositive("mobilisation_distance",
                         "tangential displacement that mobilises full friction, m (stick stiffness "
                         "mu F_n / d; default: the paper's mu * penalty)"),
        optional("plane_point", ParameterKind::Vector3, "a point of a plane seabed, m"),
        optional("plane_normal", ParameterKind::Vector3, "upward normal of a plane seabed"),
        optional("profile_distance", ParameterKind::NumberList,
                 "profile: horizontal distances along profile_direction from profile_origin, m"),
        optional("profile_depth", ParameterKind::NumberList,
                 "profile: water depth at each distance, m (linear in between)"),
        optional("profile_direction", ParameterKind::Vector3,
                 "profile: horizontal direction of the distances (default [1, 0, 0])"),
        optional("profile_origin", ParameterKind::Vector3,
                 "profile: where distance 0 is (default [0, 0, 0]; z ignored)")},
       {"water_depth", "surface_level"},
       [](const ModuleParameters& p, const Model& model, const Environment& environment) {
         return std::unique_ptr<PhysicsModule>(new Seabed(p, model, environment));
       }},
      {"hydrodynamics",
       "Morison's equation on the submerged elements: normal drag, added mass (in the mass matrix, "
       "normal directions), Froude-Krylov; optional tangential drag; the water moves with the "
       "`waves` module and a current.",
       {number("drag_coefficient", 1.0, 0, "normal drag coefficient C_d, on the diameter"),
        number("added_mass_coefficient", 1.0, 0, "added-mass coefficient C_a (C_m = 1 + C_a)"),
        number("tangential_drag_coefficient", 0.0, 0,
               "skin-friction coefficient C_t along the axis, on the perimeter pi D (0: none)"),
        optional("hydrodynamic_diameter", ParameterKind::Number,
                 "diameter the water sees, m (default: each section's outer diameter)"),
        number("current_speed", 0.0, 0, "uniform current, m/s"),
        number("current_direction", 0.0, -360, "direction the current flows to, deg from +x"),
        optional("current_depths", ParameterKind::NumberList,
                 "current profile: depths below the surface, m (with current_speeds and "
                 "current_directions, linear in between)"),
        optional("current_speeds", ParameterKind::NumberList, "current profile: speeds, m/s"),
        optional("current_directions", ParameterKind::NumberList,
                 "current profile: directions, deg from +x")},
       {"water_density", "surface_level"},
       [](const ModuleParameters& p, const Model& model, const Environment&) {
         return std::unique_ptr<PhysicsModule>(new Hydrodynamics(p, model));
       }},
  };
  return catalogue;
}

const ModuleInfo* findModule(const std::string& name) {
  for (const ModuleInfo& info : moduleCatalogue())
    if (info.name == name) return &info;
  return nullptr;
}

}  // namespace pipelay
