"""
A convoy and opposing traffic
=============================

Two quarter cars and an opposing sprung mass (``examples/bridge/convoy.toml``) on the classic 25 m
span, each with its own speed, entry time and contact state.
"""

import dataclasses
from pathlib import Path

from wheelhop.analysis.studies.bridge import format_crossing
from wheelhop.analysis.studies.bridge_case import BridgeCase
from wheelhop.analysis.studies.bridge_plots import crossing_figure

here = Path(__file__).resolve().parent if "__file__" in globals() else Path.cwd()
text = (here / "bridge" / "convoy.toml").read_text(encoding="utf-8")
case = BridgeCase.from_toml(text, source="convoy.toml")
case = dataclasses.replace(case, structure=dataclasses.replace(case.structure, N=10))
result = case.run()
print(format_crossing(result))
fig = crossing_figure(result)
