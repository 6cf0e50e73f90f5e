"""Tools around the MPC: the benchmark (``slipwalk bench``), the stress campaign
(``slipwalk stress``) and the capture bound it measures pushes against (``capture``)."""
