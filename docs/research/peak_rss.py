"""Peak resident memory of a final render at several sizes (issue: an
8192x8192 render peaked near 10 GB). Each size renders in a fresh process
(tools/render.py, the default Mandelbulb view, to a multilayer EXR: Combined
and Steps); its peak RSS is the child's ru_maxrss.

    .venv/bin/python docs/research/peak_rss.py 2048 4096 8192

On llvmpipe the GPU's textures live in the same process memory, so the
figures include them (3 RGBA32F images: 48 bytes a pixel)."""

import os
import resource
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

SCRIPT = r'''
import sys
sys.path.insert(0, %(root)r)
from tools import render
sys.exit(render.main(sys.argv[1:]))
'''


def main():
    sizes = [int(a) for a in sys.argv[1:]] or [2048, 4096, 8192]
    work = tempfile.mkdtemp(prefix="ft-rss-")
    print("| size | render result MB | peak RSS MB | peak / result |")
    print("|---|---|---|---|")
    for n in sizes:
        proc = subprocess.run([sys.executable, "-c", SCRIPT % {"root": ROOT}, "-o", os.path.join(work, "f.exr"),
                               "--resolution", str(n), str(n), "--user-dir", os.path.join(work, "user")],
                              capture_output=True, text=True)
        peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
        if proc.returncode:
            print("%d: failed: %s" % (n, proc.stderr[-500:]))
            continue
        result_mb = n * n * 4 * (4 + 1) / 1e6  # Combined RGBA and Steps, float32
        # ru_maxrss of all children is a running maximum: sizes run small to large.
        print("| %dx%d | %.0f | %.0f | %.2f |" % (n, n, result_mb, peak / 1024.0, peak / 1024.0 / result_mb))


if __name__ == "__main__":
    main()
