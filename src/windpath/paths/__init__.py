"""From a solved MDP to the route that is flown: the policy walk, the robust path, shortcutting, continuous refinement, waypoints."""
