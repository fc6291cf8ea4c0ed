"""`vfgrasp sweep`: studies over recipe parameters. `spec` reads and checks a sweep spec, `cases` turns
it into cases with stable ids and runs one, `results` writes the rows and resumes a killed sweep,
`summary` gives the rates per parameter value and per item (docs/sweeps.md)."""
