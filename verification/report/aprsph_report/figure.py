"""Matplotlib on the Agg backend (no display) and the one way every figure of the report is saved."""

import os
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402  (after choosing the backend)

DPI = 100


def save(fig, path, tight=True):
    """Write fig as a PNG at path (creating its directory) and close it; returns path. The PNG is
    written under a temporary name and renamed, so an interrupted report never leaves half an image."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(path.name + ".partial")
    try:
        fig.savefig(partial, dpi=DPI, format="png", bbox_inches="tight" if tight else None)
        os.replace(partial, path)
    finally:
        plt.close(fig)
        partial.unlink(missing_ok=True)
    return path


def write_text(path, text):
    """Write a text file under a temporary name and rename it over path."""
    path = Path(path)
    partial = path.with_name(path.name + ".partial")
    partial.write_text(text, encoding="utf-8")
    os.replace(partial, path)
