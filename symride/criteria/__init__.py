"""Ride criteria: ISO 2631 (1985) FDP boundaries, ISO 2631-1:1997 weightings, and the criteria table
(:mod:`symride.criteria.table`: every criterion a ride reports, one module each)."""
