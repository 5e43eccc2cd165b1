"""Shared helpers for the PDF reports: provenance page, footers, tables."""
