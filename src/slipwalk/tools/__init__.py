"""Tools around the MPC: the benchmark (``slipwalk bench``) and the point-mass stress
campaign (``slipwalk stress``; the robot campaign is [`slipwalk.campaign`][slipwalk.campaign])."""
