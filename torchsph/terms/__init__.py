"""Physics terms, one file per family. See `base` for what a term is."""
from .base import RateTerm, SetTerm, Term
from .continuity import Continuity
from .diffusion import DensityDiffusion, RenormalisedDensityGradient
from .momentum import EquationOfState, Gravity, PressureForce
from .viscosity import ArtificialViscosity, LaminarViscosity
from .walls import WallGhostVelocity, WallPressure

__all__ = ["Term", "SetTerm", "RateTerm", "Continuity", "DensityDiffusion", "RenormalisedDensityGradient",
           "EquationOfState", "Gravity", "PressureForce", "ArtificialViscosity", "LaminarViscosity",
           "WallGhostVelocity", "WallPressure"]
