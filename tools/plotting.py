"""matplotlib for the tools in this folder, under whichever Python has it.

    from plotting import pyplot
    plt = pyplot("numpy")    # modules the script needs besides matplotlib

pyenv's Python has no matplotlib and Debian's has (tools/setup.sh installs python3-matplotlib):
when this Python lacks a module, the script is run again, once, under /usr/bin/python3.
"""
import importlib
import os
import sys

SYSTEM_PYTHON = "/usr/bin/python3"


def pyplot(*also):
    """matplotlib.pyplot with the Agg backend (files, no display), after importing `also`."""
    try:
        for name in also:
            importlib.import_module(name)
        import matplotlib
    except ImportError as error:
        if os.path.exists(SYSTEM_PYTHON) and not os.environ.get("PIPELAY_PLOT_REEXEC") \
                and os.path.realpath(sys.executable) != os.path.realpath(SYSTEM_PYTHON):
            os.environ["PIPELAY_PLOT_REEXEC"] = "1"
            os.execv(SYSTEM_PYTHON, [SYSTEM_PYTHON] + sys.argv)
        sys.exit("%s: %s; install python3-matplotlib%s" % (
            os.path.basename(sys.argv[0]), error, " and python3-" + " python3-".join(also) if also else ""))
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt
