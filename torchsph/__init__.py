"""torchsph: smoothed particle hydrodynamics as batched PyTorch tensor operations."""

__version__ = "0.1.0"
