"""The field registry: every particle field declared once, with its shape, unit and what it is for.

The integrator advances what is registered as a rate of a field (`role="rate"`, `of=`), drifts the
positions with what is registered as a drift rate, and applies registered position corrections; the
trajectory, ParaView and checkpoint writers take names and units from here. A term that introduces a
field declares it with `register` (the solver refuses a step whose fields are not declared).

Shapes: "scalar" (N,), "vector" (N, d), "tensor" (N, d, d), "matrix" (N, k, k) of a size of its own,
"index" (N,) integers, "pair" (P,) one value per pair of the reference pair source (a fracturing solid's
bonds, terms.fracture: carried by the state and the checkpoints, not by the trajectory).
"""
from __future__ import annotations

from dataclasses import dataclass

ROLES = ("state", "static", "rate", "drift", "drift_velocity", "position_correction", "velocity_correction",
         "auxiliary")


@dataclass(frozen=True)
class Field:
    """One particle field.

    output:  its name in trajectory.h5 and the ParaView files.
    role:    "state" (carried, integrated or set by terms), "static" (constant: written once, the mass),
             "rate" (the time derivative of the field `of`, which the integrator advances with it),
             "drift" (an acceleration that moves the positions only: the transport velocity's dv_bg),
             "drift_velocity" (a velocity added to the drift only: XSPH's correction),
             "position_correction" (a displacement added after the step: particle shifting),
             "velocity_correction" (a velocity change added after the step: conservative smoothing),
             "auxiliary" (computed by set terms for later terms: gradients, ghost velocities).
    of:      for a rate or drift, the field it advances.
    integrated_by: the body roles whose `of` field the rate advances (others keep what the terms set).
    always:  a rate every step holds, zero where no term writes it (dv, drho).
    start:   a field the integrator provides, equal to this other field at the start (v_transport = v).
    zero_start: a field the solver allocates as zeros when the scene does not give it (a solid's
             stress and plastic strain start at 0).
    saved:   written to trajectory.h5 and ParaView (False: coefficients internal to one evaluation, which
             the next one computes again; checkpoints keep every field).
    """

    name: str
    shape: str
    unit: str
    output: str
    role: str = "state"
    of: str | None = None
    integrated_by: tuple[str, ...] = ("fluid",)
    always: bool = False
    start: str | None = None
    zero_start: bool = False
    saved: bool = True


FIELDS: dict[str, Field] = {}
# the roles whose particles integrate momentum and density: fluids and deformable solids (a solid body
# that must stay put holds v fixed, bodies.Body.fixed, or does not move, Body.moves)
MOVING = ("fluid", "solid")
# the roles that carry a solid's stress: its particles, or its stress points where it has them
STRESSED = ("solid", "stress_point")


def register(field: Field) -> Field:
    """Declare a field (again with the same declaration is allowed; a different one is an error)."""
    if field.role not in ROLES:
        raise ValueError(f"field {field.name!r}: role must be one of {ROLES}, got {field.role!r}")
    if field.role in ("rate", "drift", "drift_velocity") and field.of is None:
        raise ValueError(f"field {field.name!r}: a {field.role} names the field it advances (of=)")
    known = FIELDS.get(field.name)
    if known is not None and known != field:
        raise ValueError(f"field {field.name!r} is already declared as {known}; one declaration per field")
    FIELDS[field.name] = field
    return field


def declared(name: str) -> Field:
    if name not in FIELDS:
        raise ValueError(f"field {name!r} is not declared; declare it once with torchsph.fields.register("
                         f"Field({name!r}, shape=..., unit=..., output=...)) beside the term that writes it")
    return FIELDS[name]


def rates(names) -> list[Field]:
    """The rate fields among `names`, in the order given."""
    return [FIELDS[n] for n in names if n in FIELDS and FIELDS[n].role == "rate"]


for _f in (
    Field("x", "vector", "m", "position"),
    Field("v", "vector", "m/s", "velocity"),
    Field("rho", "scalar", "kg/m^3", "density"),
    Field("m", "scalar", "kg", "mass", role="static"),
    Field("a_ext", "vector", "m/s^2", "external_acceleration", role="static"),  # a load per particle (terms.momentum)
    Field("p", "scalar", "Pa", "pressure", zero_start=True),  # set terms write it on their own bodies
    Field("e", "scalar", "J/kg", "internal_energy"),
    # rates: Monaghan (2005) leapfrog advances each field `of` with its rate (integrators.KickDriftKick)
    Field("dv", "vector", "m/s^2", "acceleration", role="rate", of="v", always=True, integrated_by=MOVING),
    Field("drho", "scalar", "kg/(m^3 s)", "density_rate", role="rate", of="rho", always=True,
          integrated_by=MOVING + ("stress_point",)),
    Field("de", "scalar", "W/kg", "internal_energy_rate", role="rate", of="e", integrated_by=MOVING),
    # the transport-velocity formulation (terms.transport): dv_bg moves the particles only, and the terms
    # see the velocity of that drift as v_transport
    Field("dv_bg", "vector", "m/s^2", "dv_bg", role="drift", of="x"),
    Field("v_transport", "vector", "m/s", "v_transport", role="auxiliary", start="v"),
    Field("shift", "vector", "m", "shift", role="position_correction", of="x"),
    Field("wall_normal", "vector", "1", "wall_normal"),
    Field("v_ghost", "vector", "m/s", "wall_ghost_velocity", role="auxiliary"),
    Field("grad_rho", "vector", "kg/m^4", "density_gradient", role="auxiliary"),
    Field("grad_p", "vector", "Pa/m", "pressure_gradient", role="auxiliary"),
    Field("grad_v", "tensor", "1/s", "velocity_gradient", role="auxiliary"),
    Field("operator_level", "index", "1", "operator_level", role="auxiliary"),
    # a corrected operator's coefficients (corrections.COEFFICIENTS): the value's a, b and the gradient's
    # c, L, which weigh V_j W_ij and V_j grad W_ij; fpm2's inverse normal matrices (entries of mixed units)
    Field("correction_a", "scalar", "1", "correction_a", role="auxiliary", saved=False),
    Field("correction_b", "vector", "m", "correction_b", role="auxiliary", saved=False),
    Field("correction_c", "vector", "1/m", "correction_c", role="auxiliary", saved=False),
    Field("correction_L", "tensor", "1", "correction_L", role="auxiliary", saved=False),
    Field("correction_C", "matrix", "1", "correction_C", role="auxiliary", saved=False),
    Field("vol", "scalar", "m^d", "particle_volume", role="auxiliary"),
    Field("colour", "scalar", "1", "colour"),
    Field("colour_gradient", "vector", "1/m", "colour_gradient", role="auxiliary"),
    Field("curvature", "scalar", "1/m", "curvature", role="auxiliary"),
    # solids (terms.solids): the deviatoric stress S, its Jaumann rate, the artificial stress R / rho^2
    Field("S", "tensor", "Pa", "deviatoric_stress", integrated_by=STRESSED, zero_start=True),
    Field("plastic_strain", "scalar", "1", "plastic_strain", integrated_by=("solid",), zero_start=True),
    Field("damage", "scalar", "1", "damage", integrated_by=("solid",), zero_start=True),
    Field("dS", "tensor", "Pa/s", "deviatoric_stress_rate", role="rate", of="S", integrated_by=STRESSED),
    Field("v_xsph", "vector", "m/s", "xsph_velocity", role="drift_velocity", of="x", saved=False),
    Field("v_smoothing", "vector", "m/s", "smoothing_velocity", role="velocity_correction", of="v", saved=False),
    Field("tensile_unstable", "scalar", "1", "swegle_unstable_pairs", role="auxiliary"),
    Field("solid_L", "tensor", "1", "solid_gradient_correction", role="auxiliary", saved=False),
    Field("artificial_stress", "tensor", "m^5/(kg s^2)", "artificial_stress", role="auxiliary", saved=False),
):
    register(_f)
