//! The smallest zip writer `np.load` accepts: stored members (no compression), no zip64, as
//! `np.savez` writes them.

use std::io::Write;

/// Local header + data per member, then the central directory and its end record.
pub fn write_stored(out: &mut impl Write, members: &[(String, Vec<u8>)]) -> std::io::Result<()> {
    let mut central = Vec::new();
    let mut offset: u32 = 0;
    for (name, data) in members {
        let size = u32::try_from(data.len()).map_err(|_| std::io::Error::other("member over 4 GiB"))?;
        let crc = crc32fast::hash(data);
        // version needed 2.0, no flags, method 0 (stored), time and date 0 (1980-01-01).
        let common = |h: &mut Vec<u8>| {
            h.extend_from_slice(&20u16.to_le_bytes());
            h.extend_from_slice(&[0; 2 + 2 + 2 + 2]);
            h.extend_from_slice(&crc.to_le_bytes());
            h.extend_from_slice(&size.to_le_bytes());
            h.extend_from_slice(&size.to_le_bytes());
            h.extend_from_slice(&(name.len() as u16).to_le_bytes());
            h.extend_from_slice(&0u16.to_le_bytes());
        };
        let mut local = b"PK\x03\x04".to_vec();
        common(&mut local);
        local.extend_from_slice(name.as_bytes());
        out.write_all(&local)?;
        out.write_all(data)?;

        central.extend_from_slice(b"PK\x01\x02");
        central.extend_from_slice(&20u16.to_le_bytes()); // made by
        common(&mut central);
        central.extend_from_slice(&[0; 2 + 2 + 2 + 4]); // comment, disk, attributes
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(name.as_bytes());
        offset =
            offset.checked_add(local.len() as u32 + size).ok_or_else(|| std::io::Error::other("archive over 4 GiB"))?;
    }
    out.write_all(&central)?;
    let count = members.len() as u16;
    let mut end = b"PK\x05\x06".to_vec();
    end.extend_from_slice(&[0; 4]); // this disk, disk of the directory
    end.extend_from_slice(&count.to_le_bytes());
    end.extend_from_slice(&count.to_le_bytes());
    end.extend_from_slice(&(central.len() as u32).to_le_bytes());
    end.extend_from_slice(&offset.to_le_bytes());
    end.extend_from_slice(&0u16.to_le_bytes());
    out.write_all(&end)
}
