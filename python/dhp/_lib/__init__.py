"""Mechanism shared by dhp's modules and private to the package (polars' ``_utils``):
nothing here is a concept of the domain."""
