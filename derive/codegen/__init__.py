"""Code generation: SymPy -> CasADi -> C, and the Jinja2-rendered wrappers."""
