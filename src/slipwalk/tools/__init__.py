"""Tools around the MPC: the benchmark (``slipwalk bench``) and the stress campaign
(``slipwalk stress``)."""
