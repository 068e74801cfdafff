# Lay-down: the end of the paper's J-lay pipe (de Vries 2019, Section 8.3; 200 m, 50 m of water) is
# handed to the A&R cable at the vessel and lowered to the seabed while the vessel moves ahead, then
# the cable is let go. Not a figure of the paper: the installation sequence the checkpoint/restart
# issue asks for, showing the winch (cable tension and paid-out length in history.csv), the stop
# condition, the release and the summary over all stages (summary.csv).
#
# The line is the pipe (20 elements) and 10 m of A&R wire rope (10 elements) joined to its end:
#  settle, lift, to_vessel  the static J-lay of jlay_static_8_3.yaml, the cable's top on the hang-off
#                           point (the pipe end 10 m below it) - here lifted with the cable held
#                           straight, as a slack wire has no static stiffness to speak of;
#  lower                    dynamic: the winch pays out at 0.5 m/s (reached over 10 s), the vessel
#                           moves ahead at 0.2 m/s; the stage stops when the pipe end is 8 cm above
#                           its resting height on the seabed (-49.838 m);
#  release                  dynamic, 20 s: the cable is let go (its elements leave the model) and
#                           the pipe settles, straight on the seabed: its end 200 m from the anchor.
# The wire: 64 mm, EA 2e8 N, 17 kg/m, EI 1000 N m^2 (`cable: true`: its bending is not checked).
# 1064 + 200 time steps at 2.2 and 1.4 Newton iterations per step, 0.8 s for the whole run (2-core
# EPYC sandbox, Release). With the seabed's force HHT-averaged (before it acted at each step's
# end) the landing of the pipe end needed 5.7 iterations per step and cut-backs: 19.8 s.
#
# Run: build/pipelay inputs/installation/laydown.yaml
# Buoyancy by the effective-tension model (physics/buoyancy/buoyancy.h): Archimedes' force on each
# element, so the joint of pipe and wire, and the pipe end the release leaves, are capped ends. The
# pressure model (the paper's) leaves the step between the pipe's and the wire's areas without
# water pressure: the pipe end then acts as an open end, the winch tension is too high by up to
# P (A_pipe - A_wire), about 36 kN at 45 m, and the laid pipe keeps an effective tension of q_b h.
title: "Lay-down of the J-lay pipe on its A&R cable"
sections:
  - name: table4
    outer_diameter: 0.32385
    wall_thickness: 0.0175
    youngs_modulus: 207.0e9
    poisson_ratio: 0.3
    density: 7700
  - name: ar_wire
    outer_diameter: 0.064
    wall_thickness: 0.0319
    youngs_modulus: 100.0e9
    poisson_ratio: 0.3
    density: 7850
    EA: 2.0e8
    EI: 1000
    GJ: 1000
    mass_per_length: 17
    cable: true
lines:
  - name: pipe
    start: [-200, 0, -50]
    end: [10, 0, -50]
    segments:
      - {name: pipe, section: table4, length: 200, elements: 20}
      - {name: cable, section: ar_wire, length: 10, elements: 10}
environment:
  water_depth: 50
  water_density: 1025
  surface_level: 0
modules:
  beam: {}
  gravity: {}
  buoyancy: {model: effective_tension}
  seabed: {penalty: 1.0e8, axial_friction: 0, lateral_friction: 0.5, mobilisation_distance: 0.02}
  vessel: {reference: [0, 0, 10], heading: 0}
  hydrodynamics: {drag_coefficient: 1.0, added_mass_coefficient: 1.0}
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
      - {node: pipe.pipe.end, displacement: [-10, 0, 50]}
      - {node: pipe.end, displacement: [-10, 0, 50]}
    loads:
      - {node: pipe.start, force: [-25000, 0, 0]}
  - name: to_vessel
    load_steps: 10
    boundary_conditions:
      - {node: pipe.start, fix: [y, rx]}
      - {node: pipe.end, follow_vessel: true}
    loads:
      - {node: pipe.start, force: [-25000, 0, 0]}
  - name: lower
    type: dynamic
    duration: 200
    time_step: 0.1
    alpha: -0.3
    output_every: 10
    vessel_speed: 0.2
    winch: {segment: pipe.cable, speed: 0.5, ramp: 10}
    stop_when: {node: pipe.pipe.end, z_below: -49.75}
    history: [pipe.pipe.end]
    boundary_conditions:
      - {node: pipe.start, fix: [x, y, z, rx]}
      - {node: pipe.end, follow_vessel: true}
  - name: release
    type: dynamic
    duration: 20
    time_step: 0.1
    alpha: -0.3
    output_every: 10
    vessel_speed: 0
    release: [pipe.cable]
    history: [pipe.pipe.end]
    boundary_conditions:
      - {node: pipe.start, fix: [x, y, z, rx]}
