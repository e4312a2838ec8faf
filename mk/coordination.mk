# Beyond the paper: DRL-CA and DRL-Lenient beside DRL-Independent and CRL (tools/reproduce_coordination.sh).
.PHONY: reproduce-coordination
reproduce-coordination: build
	DRL_BUILD=$(abspath $(BUILD)) tools/reproduce_coordination.sh $(RESULTS)/coordination
