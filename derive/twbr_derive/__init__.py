"""twbr's derivation step: models in the paper's terms → Lagrange/Routh (CasADi) → IR."""

__version__ = "0.1.0"
