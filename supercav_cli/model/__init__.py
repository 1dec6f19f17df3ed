"""Vehicle physics written once as CasADi-differentiable functions (SI units throughout)."""
