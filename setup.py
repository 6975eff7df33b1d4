"""Builds the compiled runtime from generated/ (see zmpkit.derive.codegen for what is there)."""
from setuptools import setup

setup()
