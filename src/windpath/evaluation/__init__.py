"""What a route or a policy costs: timing along routes, Monte-Carlo flights, analytic Zermelo optima."""
