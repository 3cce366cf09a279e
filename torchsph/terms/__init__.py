"""Physics terms, one file per family. See `base` for what a term is."""
from .base import ConstraintTerm, RateTerm, SetTerm, Term
from .contact import PenaltyContact
from .fracture import BondFailure, CrackContact
from .conduction import HeatConduction, HeatFluxWall, IsothermalWall
from .continuity import Continuity
from .corrections import GradientCorrection
from .diffusion import DensityDiffusion, RenormalisedDensityGradient
from .energy import ThermalEnergy
from .shifting import ParticleShifting
from .plasticity import JohnsonCookReturn, RadialReturn
from .solids import (DeviatoricWork, HookeStressRate, SolidPressure, StressForce, SwegleCriterion, TensileArtificialStress,
                     VelocityGradient, XSPH, ConservativeSmoothing)
from .splash import SplashTensionRelease
from .total_lagrangian import (DeformationGradient, HourglassControl, HyperelasticStress, PiolaForce,
                               ReferenceVelocityGradient, ReferenceViscosity)
from .surface_tension import ColourGradient, InterfaceCurvature, SurfaceTensionForce, surface_tension_terms
from .transport import ArtificialStress, SummationDensity, TransportVelocity
from .momentum import EquationOfState, ExternalForce, Gravity, PressureForce
from .riemann import FirstOrder, Muscl, NumberVolume, PrimitiveGradients, RiemannFlux, RiemannWall
from .viscosity import ArtificialViscosity, LaminarViscosity
from .walls import WallGhostVelocity, WallPressure

__all__ = ["Term", "SetTerm", "RateTerm", "ConstraintTerm", "HeatConduction", "HeatFluxWall", "IsothermalWall", "Continuity", "GradientCorrection", "DensityDiffusion", "RenormalisedDensityGradient",
           "EquationOfState", "Gravity", "PressureForce", "ArtificialViscosity", "LaminarViscosity",
           "WallGhostVelocity", "WallPressure", "ParticleShifting", "SplashTensionRelease", "ThermalEnergy", "FirstOrder", "Muscl", "NumberVolume", "PrimitiveGradients",
           "ColourGradient", "InterfaceCurvature", "SurfaceTensionForce", "surface_tension_terms",
           "RiemannFlux", "RiemannWall", "HookeStressRate", "JohnsonCookReturn", "RadialReturn", "SolidPressure", "StressForce", "SwegleCriterion", "XSPH", "ConservativeSmoothing", "DeviatoricWork",
           "TensileArtificialStress", "VelocityGradient", "ArtificialStress", "SummationDensity", "TransportVelocity",
           "DeformationGradient", "HourglassControl", "HyperelasticStress", "PiolaForce", "ReferenceViscosity",
           "PenaltyContact", "ExternalForce", "BondFailure", "CrackContact", "ReferenceVelocityGradient"]
