"""What the experiment scripts share to write their figures and tables (one copy of each):

  pyplot()                    matplotlib.pyplot on the non-interactive Agg backend
  save(fig, path, dpi, ...)   a PNG written to a temporary name, renamed, the figure closed
  write_text(path, text)      a text file (table, report) written the same way
  cpu_model()                 the CPU's model name from /proc/cpuinfo ("" where there is none)
  git_commit()                the short hash of HEAD of the checkout the script runs in

A file under its final name is whole: a script that fails half-way leaves the old one or none
(the project's rule for every output, docs/output.md). The scripts add this folder to sys.path.
"""
import os
import subprocess


def pyplot():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    return plt


def save(fig, path, dpi, tight=True, make_dirs=False):
    """Writes `fig` as PNG to PATH.tmp.png, renames it to `path` and closes the figure.
    tight: crop to the drawn content (bbox_inches="tight"); make_dirs: create path's folder."""
    import matplotlib.pyplot as plt
    if make_dirs and os.path.dirname(path):
        os.makedirs(os.path.dirname(path), exist_ok=True)
    tmp = path + ".tmp.png"
    fig.savefig(tmp, dpi=dpi, format="png", **({"bbox_inches": "tight"} if tight else {}))
    plt.close(fig)
    os.replace(tmp, path)


def write_text(path, text, newline=None):
    """Writes `text` to PATH.tmp and renames it to `path`."""
    tmp = path + ".tmp"
    with open(tmp, "w", newline=newline) as f:
        f.write(text)
    os.replace(tmp, path)


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return ""


def git_commit():
    return subprocess.run(["git", "rev-parse", "--short", "HEAD"], capture_output=True,
                          text=True).stdout.strip()
