//! Berkeley section sizes (text, data, bss) of an ELF image, as `llvm-size` counts them, from
//! the section headers read with the `object` crate.

use anyhow::{Context, Result};
use object::elf::{FileHeader32, SHF_ALLOC, SHF_EXECINSTR, SHF_WRITE, SHT_NOBITS};
use object::read::elf::{FileHeader, SectionHeader};
use object::Endianness;

/// Berkeley section sizes, bytes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Sizes {
    /// Allocated sections that are executable or read-only.
    pub text: u64,
    /// Other allocated sections with contents.
    pub data: u64,
    /// Allocated or writable `NOBITS` sections.
    pub bss: u64,
}

/// text/data/bss of an ELF32 image, as `llvm-size` (Berkeley format) counts them (module
/// docs of the binary).
pub fn berkeley_sizes(elf: &[u8]) -> Result<Sizes> {
    let header = FileHeader32::<Endianness>::parse(elf).context("not an ELF32 file")?;
    let endian = header.endian().context("ELF byte order")?;
    let sections = header
        .sections(endian, elf)
        .context("ELF section headers")?;
    let mut sizes = Sizes::default();
    for s in sections.iter() {
        let (kind, flags, size) = (
            s.sh_type(endian),
            s.sh_flags(endian),
            u64::from(s.sh_size(endian)),
        );
        let alloc = flags & SHF_ALLOC != 0;
        let write = flags & SHF_WRITE != 0;
        if alloc && (flags & SHF_EXECINSTR != 0 || !write) {
            sizes.text += size;
        } else if alloc && kind != SHT_NOBITS {
            sizes.data += size;
        } else if flags & (SHF_ALLOC | SHF_WRITE) != 0 && kind == SHT_NOBITS {
            sizes.bss += size;
        }
    }
    Ok(sizes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use object::elf::{SHT_PROGBITS, SHT_STRTAB};

    /// A minimal little-endian ELF32 header and section table: (type, flags, size) per
    /// section and a last, empty section-name table, built byte by byte (ELF specification
    /// offsets), not with `object`.
    fn elf(sections: &[(u32, u32, u32)]) -> Vec<u8> {
        let shoff = 52usize;
        let strtab = sections.len();
        let mut b = vec![0u8; shoff + 40 * (strtab + 1) + 1];
        // Magic, ELFCLASS32, ELFDATA2LSB, EV_CURRENT.
        b[..7].copy_from_slice(b"\x7fELF\x01\x01\x01");
        b[0x14..0x18].copy_from_slice(&1u32.to_le_bytes()); // e_version
        b[0x20..0x24].copy_from_slice(&(shoff as u32).to_le_bytes());
        b[0x28..0x2a].copy_from_slice(&52u16.to_le_bytes()); // e_ehsize
        b[0x2e..0x30].copy_from_slice(&40u16.to_le_bytes());
        b[0x30..0x32].copy_from_slice(&(strtab as u16 + 1).to_le_bytes());
        b[0x32..0x34].copy_from_slice(&(strtab as u16).to_le_bytes()); // e_shstrndx
        let h = shoff + 40 * strtab;
        b[h + 4..h + 8].copy_from_slice(&SHT_STRTAB.to_le_bytes());
        b[h + 16..h + 20].copy_from_slice(&(h as u32 + 40).to_le_bytes()); // one NUL byte
        b[h + 20..h + 24].copy_from_slice(&1u32.to_le_bytes());
        for (i, &(kind, flags, size)) in sections.iter().enumerate() {
            let h = shoff + 40 * i;
            b[h + 4..h + 8].copy_from_slice(&kind.to_le_bytes());
            b[h + 8..h + 12].copy_from_slice(&flags.to_le_bytes());
            b[h + 20..h + 24].copy_from_slice(&size.to_le_bytes());
        }
        b
    }

    #[test]
    fn berkeley_sizes_follow_llvm_size() {
        let (alloc, write, exec) = (SHF_ALLOC, SHF_WRITE, SHF_EXECINSTR);
        let image = elf(&[
            (0, 0, 0),                          // null section
            (SHT_PROGBITS, alloc, 0x400),       // .vector_table
            (SHT_PROGBITS, alloc | exec, 1000), // .text
            (SHT_PROGBITS, alloc, 200),         // .rodata
            (SHT_PROGBITS, alloc | write, 12),  // .data
            (SHT_NOBITS, alloc | write, 8),     // .bss
            (SHT_NOBITS, alloc | write, 4),     // .uninit
            (SHT_PROGBITS, 0, 5000),            // .debug_info: not counted
        ]);
        assert_eq!(
            berkeley_sizes(&image).unwrap(),
            Sizes {
                text: 0x400 + 1000 + 200,
                data: 12,
                bss: 12
            }
        );
        assert!(berkeley_sizes(b"not an elf").is_err());
        assert!(berkeley_sizes(&image[..60]).is_err(), "truncated table");
    }
}
