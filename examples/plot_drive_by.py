"""
Drive-by bridge frequencies
===========================

The span's first frequency read from the accelerations of a vehicle crossing it
:cite:p:`yang2004,yang2005`: the quarter car at 36 km/h on the classic 25 m span, on a smooth
deck, on an ISO 8608 class A road, and parked at mid-span while a 300 kN force crosses.
"""

from wheelhop.analysis.studies.bridge import drive_by, format_drive_by
from wheelhop.analysis.studies.bridge_case import BridgeCase
from wheelhop.analysis.studies.bridge_plots import drive_by_figure
from wheelhop.model import Passage, from_kmh
from wheelhop.model.physics.crossing import CrossingStructure

case = BridgeCase(passages=(Passage(V=from_kmh(36)),), structure=CrossingStructure(N=8))
found = drive_by(case)
print(format_drive_by(found))
fig = drive_by_figure(found)
