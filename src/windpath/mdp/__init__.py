"""The grid MDP as a stencil: transition masses, leg lengths and times, uncertainty models, reachability."""
