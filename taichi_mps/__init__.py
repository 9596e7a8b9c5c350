"""taichi-mps: MPS (Moving Particle Semi-implicit) gas-liquid flow on Taichi."""

from .materials import WATER, Fluid
from .numerics import TWO_FLUID_SHIFTING, Numerics
from .particles import Kind
from .presets import preset
from .scene import Scene
from .simulation import Simulation, SimulationError

__all__ = ["Fluid", "WATER", "Kind", "Numerics", "TWO_FLUID_SHIFTING", "preset", "Scene", "Simulation",
           "SimulationError"]
__version__ = "0.1.0"
