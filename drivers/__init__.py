"""Device protocols, the cell factory and the drivers (mock, sim, RealSense, Dynamixel, MG400)."""

from drivers.cell import Cell, load_cell_config, make_cell
from drivers.protocols import Arm, Camera, Clock, Feeder, ForceSensor, Hand, Motion

__all__ = ["Arm", "Camera", "Cell", "Clock", "Feeder", "ForceSensor", "Hand", "Motion",
           "load_cell_config", "make_cell"]
