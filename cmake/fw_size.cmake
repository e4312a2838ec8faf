# The firmware size check, run by the AVR build after linking (firmware/CMakeLists.txt):
#   cmake -DAVR_SIZE=avr-size -DELF=drl-fw.elf -DOUT=size.txt -DAPP_MAX=18432 -DBOOT_MAX=1024
#         -DRAM=4096 -DSTACK=512 -P fw_size.cmake
# The application (.text + .data, whose initial values sit in flash) must end below policy
# slot 0; the boot code must fit its 1 KB; .data + .bss must leave STACK bytes of RAM. Writes
# OUT and prints it; when the image does not fit, writes no OUT and fails.
execute_process(COMMAND ${AVR_SIZE} -A ${ELF} OUTPUT_VARIABLE sections RESULT_VARIABLE rc)
if(rc)
  message(FATAL_ERROR "${AVR_SIZE} -A ${ELF} failed")
endif()
foreach(s text data bss bootloader)
  set(${s} 0)
  if(sections MATCHES "\n\\.${s}[ \t]+([0-9]+)")
    set(${s} ${CMAKE_MATCH_1})
  endif()
endforeach()
math(EXPR flash "${text} + ${data}")
math(EXPR sram "${data} + ${bss}")
math(EXPR flash_pm "(2000 * ${flash} / ${APP_MAX} + 1) / 2")
math(EXPR sram_pm "(2000 * ${sram} / ${RAM} + 1) / 2")
# one decimal of a per-mille figure, rounded
math(EXPR flash_i "${flash_pm} / 10")
math(EXPR flash_d "${flash_pm} % 10")
math(EXPR sram_i "${sram_pm} / 10")
math(EXPR sram_d "${sram_pm} % 10")
set(report "flash_app_bytes ${flash} of ${APP_MAX} (${flash_i}.${flash_d} %)
flash_boot_bytes ${bootloader} of ${BOOT_MAX}
sram_static_bytes ${sram} of ${RAM} (${sram_i}.${sram_d} %), stack reserve ${STACK}
policy_slot_bytes 22528 x 2 (22272 bytes of policy each)
")
math(EXPR ram_max "${RAM} - ${STACK}")
file(REMOVE ${OUT})
if(flash GREATER APP_MAX OR bootloader GREATER BOOT_MAX OR sram GREATER ram_max)
  message(FATAL_ERROR "${report}FIRMWARE DOES NOT FIT: ${ELF}: application ${flash} bytes "
                      "(at most ${APP_MAX}), boot code ${bootloader} (at most ${BOOT_MAX}), "
                      ".data + .bss ${sram} (at most ${ram_max})")
endif()
file(WRITE ${OUT} "${report}")
message("${report}")
