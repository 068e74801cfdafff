# Abandonment and recovery: the J-lay pipe's end is lowered to the seabed on the A&R cable
# (abandon), left there with the vessel holding position (leave), and picked up again (recover).
# Not a figure of the paper: the installation sequence of the checkpoint/restart issue. The first
# stages are those of laydown.yaml (which explains the line: pipe plus 10 m of A&R wire).
#
#  abandon   dynamic: pay out at 0.5 m/s (ramped over 10 s), vessel ahead at 0.2 m/s, until the
#            pipe end is 8 cm above its resting height;
#  leave     dynamic, 30 s: vessel still, winch stopped: the pipe lies on the seabed, the cable
#            holds it lightly;
#  recover   dynamic: pay in at 0.5 m/s while the vessel backs at 0.2 m/s, until the pipe end is
#            back 20 m below the surface.
#
# The two phases as two runs, restarting from the checkpoint the first one leaves at the end of
# `leave` (see README.md):
#   build/pipelay inputs/installation/abandonment_recovery.yaml -o out/ar
#   build/pipelay inputs/installation/abandonment_recovery.yaml -o out/ar_recovered \
#     --restart out/ar/checkpoints/05_leave_end.h5 --from-stage recover
# Buoyancy by the effective-tension model (physics/buoyancy/buoyancy.h): Archimedes' force on each
# element, so the joint of pipe and wire, and the pipe end the release leaves, are capped ends. The
# pressure model (the paper's) leaves the step between the pipe's and the wire's areas without
# water pressure: the pipe end then acts as an open end, the winch tension is too high by up to
# P (A_pipe - A_wire), about 36 kN at 45 m, and the laid pipe keeps an effective tension of q_b h.
title: "Abandonment and recovery of the J-lay pipe on its A&R cable"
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
  - name: abandon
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
  - name: leave
    type: dynamic
    duration: 30
    time_step: 0.1
    alpha: -0.3
    output_every: 10
    vessel_speed: 0
    history: [pipe.pipe.end]
    boundary_conditions:
      - {node: pipe.start, fix: [x, y, z, rx]}
      - {node: pipe.end, follow_vessel: true}
  - name: recover
    type: dynamic
    duration: 200
    time_step: 0.1
    alpha: -0.3
    output_every: 10
    vessel_speed: -0.2
    winch: {segment: pipe.cable, speed: -0.5, ramp: 10}
    stop_when: {node: pipe.pipe.end, z_above: -20}
    history: [pipe.pipe.end]
    boundary_conditions:
      - {node: pipe.start, fix: [x, y, z, rx]}
      - {node: pipe.end, follow_vessel: true}
