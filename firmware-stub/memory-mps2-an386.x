/* QEMU mps2-an386 (Cortex-M4F): 4 MiB code SRAM at 0x0, 4 MiB SRAM at 0x2000_0000. */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 4M
  RAM   : ORIGIN = 0x20000000, LENGTH = 4M
}

/* The rule store's RAM flash (src/flash.rs): a board without a flash
   controller keeps its "flash" in RAM, apart from the statics, neither
   loaded nor zeroed (the firmware erases it before use). After .uninit, so
   cortex-m-rt's _stack_end lies above it. */
SECTIONS
{
  .flash_ram (NOLOAD) : ALIGN(4)
  {
    *(.flash_ram .flash_ram.*);
  } > RAM
} INSERT AFTER .uninit;
