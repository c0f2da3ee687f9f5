"""The workflows users run, each a plain function over immutable data: plan, paper, compare, validate, distributed."""
