"""Campaigns: the virtual test matrix of a tire on a soil, run, stored, identified, tabulated."""
