"""Stage-plan texts the plan tests share: one names an unknown contact law, one IPOPT options."""

PLAN = """name = "bad"
description = "a middle stage names a contact law that does not exist"

[[stages]]
name = "one"
model = "static"
N = 30
contact = "relaxed"

[[stages]]
name = "two"
model = "dynamic"
contact = "stiff"
"""

IPOPT_PLAN = """name = "tuned"
description = "2S with IPOPT options of its own on the pseudo-static stage"

[[stages]]
name = "pseudo-static"
model = "static"
N = 30
contact = "relaxed"
[stages.ipopt]
mu_init = 0.01
max_soc = 2

[[stages]]
name = "dynamic"
model = "dynamic"
contact = "nominal"
max_iter = 5
"""
