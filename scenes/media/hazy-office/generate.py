#!/usr/bin/env python3
"""The library's office (scenes/office/generate.py, imported, not copied) filled with a light haze.
The office is closed (its window is a daylight pane set back in the opening, sealing it), so the
haze is the medium filling the whole scene (TWOPASS_scene_medium): no boundary mesh, and no light
can leave through it into an infinite medium."""

import os
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools"))
import gltfgen as g  # noqa: E402

office = g.library_generator("office")

HAZE_SIGMA_S = (0.035, 0.040, 0.045)  # 1/m, a little bluer (finer particles scatter blue more)
HAZE_SIGMA_A = (0.003, 0.003, 0.003)  # 1/m
HAZE_G = 0.6                          # forward scattering, as aerosol haze


def build():
    s = office.build()
    s.name = "hazy-office"
    s.description = "the office filled with a light haze"
    s.scene_medium(HAZE_SIGMA_A, HAZE_SIGMA_S, HAZE_G)
    return s


if __name__ == "__main__":
    build().write(g.output_folder(__file__), "hazy-office")
