"""Signed distance: CPU distance estimators (float64 numpy) used where a
GPU is not at hand (camera clearance, CPU bake fallback)."""
