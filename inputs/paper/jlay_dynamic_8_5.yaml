# de Vries et al. (2019), Section 8.5, Figures 14-20: the static J-lay of jlay_static_8_3.yaml,
# then 180 s of lay in an irregular sea.
#
# Stages 1-2 are those of the static scene (settle on the seabed, lift the end 60 m). Stage 3 moves
# the end onto the vessel's hang-off point at t = 0 (the centre of motion, 10 m above the water).
# Stage 4 integrates 180 s with HHT-alpha (alpha = -0.3, dt = 0.1 s, 1800 steps): the first end is
# held in all three directions (the paper holds it by penalty; here it is a support), the last
# follows the vessel in a Pierson-Moskowitz sea, Hs = 3 m, Tz = 7 s, travelling at 110 deg to the
# vessel's heading (100 components, seed 2019, ramped in over the first 20 s). Morison drag (C_d = 1) and added mass (C_a = 1) on
# the submerged pipe; lateral seabed friction 0.5, fully mobilised after 20 mm of sliding.
#
# Choices the paper does not give: the vessel is a 140 x 30 x 8 m box hull with closed-form RAOs
# (physics/vessel/vessel_motion.h), the friction coefficient and the Morison coefficients; alpha and
# the friction's mobilisation distance, for numerical reasons:
#  - alpha = -0.3 (near -1/3, the strongest HHT damping of high frequencies): with alpha = -0.1 the stiff,
#    undamped penalty contact (2 pi sqrt(m/p) = 0.02 s against dt = 0.1 s) feeds energy into the
#    nodes near the anchor, which end up bouncing up to 0.8 m off the bed after ~50 s. (The seabed's
#    force acts at each step's end, not HHT-averaged: averaged, smaller steps, 0.05 and 0.025 s,
#    bounced too; see README, "Contact in time steps".)
#  - mobilisation_distance 0.02 m: with the paper's stick stiffness mu * penalty (5e7 N/m per node)
#    Newton cycles between the two slip directions (physics/seabed/seabed.h): 7 iterations per step
#    and backtracking; with 20 mm, 2.4 per step (full Newton).
# history.csv of 04_lay holds the top tension, touchdown and the displacements of nodes 3, 7, 10
# and 19 (the paper's A-D: on the seabed, just above it, ~10 m above it, near the surface).
#
# What pipelay gives (2-core EPYC sandbox, Release): 1800 steps, 1.6 Newton iterations per step,
# 1.07 of them with a new tangent (full Newton: 2.2; paper: 2-3), 0.19 s for the whole run (paper:
# about 18 s); top tension 47.8-72.8 kN about the static 59.9 kN; touchdown between nodes 6 and 7
# (x = -119.2 / -109.2 m); node A (3) stays on the seabed and slides sideways by steps of
# millimetres (stick-slip), node D (19) heaves 51-54 m above its start. With the waves at 250 deg
# every lateral motion is the mirror image of 110 deg (tests/jlay_dynamic_test.cpp);
# `tools/plot_history.py OUT/04_lay` draws the histories.
# The paper gives these as plots only (Figures 14-20) and not its vessel, friction or Morison data,
# so the comparison is qualitative: same event sequence, magnitudes of the same order.
#
# Run: build/pipelay inputs/paper/jlay_dynamic_8_5.yaml
title: "de Vries 2019, 8.5: dynamic J-lay in an irregular sea"
sections:
  - name: table4
    outer_diameter: 0.32385
    wall_thickness: 0.0175
    youngs_modulus: 207.0e9
    poisson_ratio: 0.3
    density: 7700
lines:
  - name: pipe
    section: table4
    start: [-200, 0, -50]
    end: [0, 0, -50]
    elements: 20
environment:
  water_depth: 50
  water_density: 1025
  surface_level: 0
modules:
  beam: {}
  gravity: {}
  buoyancy: {}
  seabed: {penalty: 1.0e8, axial_friction: 0, lateral_friction: 0.5, mobilisation_distance: 0.02}
  waves: {type: pierson_moskowitz, hs: 3.0, tz: 7.0, direction: 110, components: 100, seed: 2019, ramp: 20}
  vessel: {reference: [0, 0, 10], heading: 0, length: 140, beam: 30, draught: 8, kg: 10}
  hydrodynamics: {drag_coefficient: 1.0, added_mass_coefficient: 1.0}
solver:
  # Modified Newton, in every stage: a step's first iteration evaluates the tangent; later ones
  # reuse it while its steps contract, and a step converges when the reused tangent's next update
  # tells an error within the tolerance (README, "Newton"). 1.07 tangents per time step instead of
  # full Newton's 2.24; the histories differ from full Newton's by about what the tolerance itself
  # allows (tools/dynamic_error_study.py --studies newton).
  newton: modified
stages:
  - name: settle
    load_steps: 1
    boundary_conditions:
      - {node: pipe.start, fix: [y, rx]}
      - {node: pipe.end, fix: [x, y]}
    loads:
      - {node: pipe.start, force: [-25000, 0, 0]}
  - name: lift
    load_steps: 5
    boundary_conditions:
      - {node: pipe.start, fix: [y, rx]}
      - {node: pipe.end, displacement: [0, 0, 60]}
    loads:
      - {node: pipe.start, force: [-25000, 0, 0]}
  - name: to_vessel
    load_steps: 2
    boundary_conditions:
      - {node: pipe.start, fix: [y, rx]}
      - {node: pipe.end, follow_vessel: true}
    loads:
      - {node: pipe.start, force: [-25000, 0, 0]}
  - name: lay
    type: dynamic
    duration: 180
    time_step: 0.1
    alpha: -0.3
    output_every: 10
    history: [pipe.node3, pipe.node7, pipe.node10, pipe.node19]
    boundary_conditions:
      - {node: pipe.start, fix: [x, y, z, rx]}
      - {node: pipe.end, follow_vessel: true}
