"""Warp DE (pipeline/metrics.warp_de) on hand-made Steps images: the mean over
8x4 pixel blocks, the GPU's 32-lane warps of an 8x8 group, of each block's
largest count."""

import numpy as np


def test_one_slow_pixel_costs_its_whole_warp(ft):
    steps = np.ones((8, 16))       # four warps: 2 blocks across, 2 up
    steps[5, 9] = 33.0             # one pixel of the upper right block
    # Per pixel the mean barely moves (1.25); the warps: (1 + 1 + 1 + 33) / 4.
    assert ft.pipeline.metrics.warp_de(steps) == 9.0
    assert steps.mean() == 1.25


def test_blocks_follow_the_gpu_rows_and_the_frame_edge(ft):
    # 9 rows x 17 columns: blocks of rows 0-3, 4-7, 8 and columns 0-7, 8-15,
    # 16; a cut block counts only its pixels inside the frame.
    steps = np.zeros((9, 17))
    steps[3, 7] = 4.0    # block (0, 0): row 3 is still the first warp's
    steps[4, 7] = 8.0    # block (1, 0): row 4 starts the second warp
    steps[8, 16] = 18.0  # block (2, 2): the corner pixel alone
    assert ft.pipeline.metrics.warp_de(steps) == (4.0 + 8.0 + 18.0) / 9


def test_a_uniform_frame_costs_its_count(ft):
    assert ft.pipeline.metrics.warp_de(np.full((36, 64), 7.0)) == 7.0
