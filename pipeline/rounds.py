"""Compute rounds (the scene's Compact Rays): a frame traced in several
dispatches, each packing the rays still going (shaders/trace_comp.glsl
FT_ROUNDS says why).

One RoundLists per drawing core, allocated while rounds are in use and
re-created on resize: two lists (a round reads one and writes the other)
and their counts. The number of rounds and each round's budget of DE steps
are fixed before the frame: the GPU never waits for the CPU to read a
count back. A round's dispatch covers the whole list capacity; the groups
past the count return at once."""

# The DE steps per ray in each round but the last (which runs the rays still
# going to the end) are pipeline/options.py round_budgets: (16, 16, 32, 64).
# The first round already ends most rays (misses, direct hits); later rounds
# grow as fewer rays are left. On an H200 at 1280x720
# (docs/results/gpu_h200_sdf_rounds_1280x720_run*.csv) this beat
# 4,4,8,8,16,16,32,32,64, 8,8,16,16,32,32,64 and 8,4,4,4,4,8,16 where rounds
# pay at all: every dispatch costs ~0.1 ms, fewer won. bench/sdf_bench.py
# --rounds measures others.

from .. import gpu_textures


def parse(text):
    """'8,4,4' -> (8, 4, 4); 'off' or '' -> () (one pass)."""
    text = text.strip().lower()
    if text in ("", "off", "none"):
        return ()
    budgets = tuple(int(v) for v in text.split(","))
    if any(b < 1 for b in budgets):
        raise ValueError("round budgets must be positive step counts, got %r" % (text,))
    return budgets


# This GPU's largest texture side, read in the first frame that asks.
max_texture_size = None


def fit(width, height):
    """Whether the lists (width x 2 height texels) fit this GPU's largest
    texture; if not, the frame is traced in one pass, the same image."""
    global max_texture_size
    if max_texture_size is None:
        import gpu
        max_texture_size = gpu.capabilities.max_texture_size_get()
    return max(width, 2 * height) <= max_texture_size


class RoundLists:
    def __init__(self):
        self.size = None
        self.lists = None   # two RGBA32UI images, 2h rows: an entry's two halves
        self.counts = None  # 3x1 R32UI: the counts take turns (shaders/trace_comp.glsl)

    def ensure(self, width, height):
        if self.size != (width, height):
            self.lists = [gpu_textures.new((width, 2 * height), 'RGBA32UI') for _ in range(2)]
            self.counts = gpu_textures.new((3, 1), 'R32UI')
            self.size = (width, height)

    def gpu_bytes(self):
        if self.size is None:
            return 0
        w, h = self.size
        return 2 * 2 * 16 * w * h + 3 * 4

    def free(self):
        self.lists = self.counts = None
        self.size = None
