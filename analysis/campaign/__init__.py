"""The fits over a campaign's runs: phi_c and verdicts, amplitudes and exponents, scaling,
conventions, relaxation lengths, and the readers the reports share. Imports analysis.run and
analysis.core."""
