/* BBC micro:bit v2 (nRF52833, Cortex-M4F), real hardware: 512 KiB flash at 0x0,
   128 KiB RAM at 0x2000_0000, no SoftDevice or bootloader (probe-rs writes the
   whole flash). Used by the `board-microbit-v2` feature (thumbv7em-none-eabihf). */
MEMORY
{
  FLASH : ORIGIN = 0x00000000, LENGTH = 512K
  RAM   : ORIGIN = 0x20000000, LENGTH = 128K
}
