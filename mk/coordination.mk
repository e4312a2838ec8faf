# Beyond the paper: DRL-CA and DRL-Lenient beside DRL-Independent and CRL, and ball-dribbling
# (tools/reproduce_coordination.sh; long: not part of `make train`).
.PHONY: reproduce-coordination
#> reproduce-coordination  DRL-CA, DRL-Lenient beside DRL and CRL, and dribbling (results/coordination)
reproduce-coordination: build
	DRL_BUILD=$(abspath $(BUILD)) tools/reproduce_coordination.sh $(RESULTS)/coordination
