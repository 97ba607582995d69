"""Datasets: built-in and procedural meshes, loaders for user collections (see docs/datasets.md)."""
