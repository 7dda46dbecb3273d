"""Rover mobility simulation: the white paper's wheel model inside rover dynamics (section IV)."""

from .control import Controller, SpeedProfile
from .dynamics import BatchModel, State, step
from .simulation import BatchResult, SimulationSettings, simulate, simulate_reference
from .terrain import SoilZone, Terrain
from .torques import REGIME_TOLERANCE, REGIMES, TorqueBalance, classify
from .vehicle import Axle, Drive, Rover, normal_loads

__all__ = [
    "Axle", "BatchModel", "BatchResult", "Controller", "Drive", "REGIMES", "REGIME_TOLERANCE", "Rover",
    "SimulationSettings", "SoilZone", "SpeedProfile", "State", "Terrain", "TorqueBalance", "classify",
    "normal_loads", "simulate", "simulate_reference", "step",
]
