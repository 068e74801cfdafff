"""The paper's J-lay scene (inputs/paper/jlay_dynamic_8_5.yaml) on another mesh, for the tools that
compare meshes (dynamic_error_study.py, benchmarks/dynamic_lay_benchmark.py).

    from jlay_mesh import on_mesh
    text = on_mesh(scene_text, elements)

The finer meshes model the same pipe on the same seabed: the seabed's penalty is per node (as the
paper's), so it is scaled by 20 / elements to keep the stiffness per metre of the 20-element
scene. Unscaled, 10^4 elements would rest on a seabed 500 times stiffer, which is another problem
(its static stages need many cut-backs), not the same one at a finer mesh.
"""
import re


def on_mesh(text, elements):
    """The scene's text with its pipe cut into `elements` elements and the penalty scaled to match."""
    text = re.sub(r"elements: 20\b", "elements: %d" % elements, text, count=1)
    penalty = float(re.search(r"penalty: ([0-9.eE+-]+)", text).group(1))
    return re.sub(r"penalty: [0-9.eE+-]+", "penalty: %.6g" % (penalty * 20 / elements), text, count=1)
