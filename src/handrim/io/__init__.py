"""Readers of raw lab files and atomic writers of results."""

from handrim.io.atomic import atomic_path, write_csv, write_json, write_text

__all__ = ["atomic_path", "write_csv", "write_json", "write_text"]
