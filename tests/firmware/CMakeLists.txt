# Tests of firmware/ (host build), host/export and host/flash.
drl_add_unit_test(test_fw_qeval SOURCES test_qeval.c LIBS drl_polexport drl_qeval m)
drl_add_unit_test(test_fw_proto SOURCES test_proto.c LIBS drl_proto)
drl_add_unit_test(test_fw_store SOURCES test_store.c LIBS drl_fw_app drl_polexport)
drl_add_unit_test(test_fw_app SOURCES test_app.c LIBS drl_fw_app drl_polexport)
