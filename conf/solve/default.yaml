# solve: optimal, FF-style and suboptimal plans with state traces. Each planner call has planner.timeout seconds.
ff: true               # the FF-style plan of planner.mode (false: skip it; with variants 0 no planner runs in solve)
variants: 2            # distinct suboptimal plans per problem, beyond the optimal and FF plans
variant_modes: [wastar, gbfs-add, gbfs-cg]   # satisficing configurations tried for variants, in order
eliminate: true        # drop the steps a planner plan does not need (greedy action elimination); records keep length_raw
unit_costs: false      # true: ignore a domain's :action-costs (every step costs 1; the optimal mode then minimises length)
