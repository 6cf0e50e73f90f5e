"""Friction over the ground: the patches and the friction under a horizon live in
[`slipwalk.mpc.friction`][slipwalk.mpc.friction] (the stage of a tick that reads them); this
module keeps their scenario-side names."""

from ..mpc.friction import FloorBelief, Patch, Terrain, consistent, horizon_friction

__all__ = ["FloorBelief", "Patch", "Terrain", "consistent", "horizon_friction"]
