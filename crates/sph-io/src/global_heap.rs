//! A check of an HDF5 file's global heap collections, run before the HDF5 library reads the file.
//!
//! Variable-length strings (the snapshot's `formulation` and `kernel` attributes) live in global
//! heap collections, the one kind of HDF5 metadata that carries no checksum in any file format
//! version. HDF5 1.14.6 loops forever on a collection holding an object with index 0 and size 0:
//! `H5HG__cache_heap_deserialize` (src/H5HGcache.c) advances by `need = size` for object 0, so a
//! zero size never advances. One flipped byte in a snapshot is enough to make `sph info` hang.
//!
//! The library loads a collection only where it finds the `GCOL` signature, so walking the
//! objects of every `GCOL` in the file, as the library would, finds every collection that could
//! stall it. The walk is a linear scan of the file (about a second per gigabyte).

use std::fs;
use std::io::{self, Read, Seek, SeekFrom};
use std::path::Path;

/// The signature at the start of an HDF5 file (after a user block of 512 x 2^k bytes, if any).
const FILE_SIGNATURE: &[u8; 8] = b"\x89HDF\r\n\x1a\n";
/// The signature of a global heap collection.
const COLLECTION_SIGNATURE: &[u8; 4] = b"GCOL";
/// The smallest collection the library accepts (`H5HG_MINSIZE`).
const MIN_COLLECTION: u64 = 4096;
/// Objects are padded to multiples of eight bytes (`H5HG_ALIGNMENT`).
const ALIGNMENT: u64 = 8;
/// The file is scanned in blocks of this many bytes.
const BLOCK: usize = 1 << 20;

/// Why the check refuses a file: the offset of a collection that would stall the library.
#[derive(Debug)]
pub(crate) enum HeapError {
    /// Reading the file failed.
    Io(io::Error),
    /// The collection at this offset holds an object that the library would parse forever.
    Stalls(u64),
}

/// Checks every global heap collection of the file at `path`. A file without the HDF5 signature,
/// or with sizes the library rejects, passes: the library then reports its own error.
pub(crate) fn check(path: &Path) -> Result<(), HeapError> {
    let mut file = fs::File::open(path).map_err(HeapError::Io)?;
    let len = file.metadata().map_err(HeapError::Io)?.len();
    let Some(size_of_lengths) = size_of_lengths(&mut file, len).map_err(HeapError::Io)? else {
        return Ok(());
    };
    let mut offset = 0u64;
    let mut block = vec![0u8; BLOCK];
    let mut hits = Vec::new();
    while offset < len {
        file.seek(SeekFrom::Start(offset)).map_err(HeapError::Io)?;
        let want = BLOCK.min((len - offset) as usize);
        file.read_exact(&mut block[..want]).map_err(HeapError::Io)?;
        let bytes = &block[..want];
        hits.extend(
            bytes
                .windows(COLLECTION_SIGNATURE.len())
                .enumerate()
                .filter(|(_, w)| *w == COLLECTION_SIGNATURE)
                .map(|(k, _)| offset + k as u64),
        );
        if want < BLOCK {
            break;
        }
        // Overlap so that a signature across two blocks is found once.
        offset += (BLOCK - COLLECTION_SIGNATURE.len() + 1) as u64;
    }
    for at in hits {
        if stalls(&mut file, len, at, size_of_lengths).map_err(HeapError::Io)? {
            return Err(HeapError::Stalls(at));
        }
    }
    Ok(())
}

/// The file's "size of lengths" from its superblock, found where the library looks for it (at 0,
/// then at 512, 1024, 2048, ...), or `None` when there is no superblock the library could use.
fn size_of_lengths(file: &mut fs::File, len: u64) -> io::Result<Option<u64>> {
    let mut at = 0u64;
    while at + 16 <= len {
        let mut head = [0u8; 16];
        file.seek(SeekFrom::Start(at))?;
        file.read_exact(&mut head)?;
        if &head[..8] == FILE_SIGNATURE {
            let size = match head[8] {
                0 | 1 => head[14],
                2 | 3 => head[10],
                _ => return Ok(None),
            };
            return Ok(matches!(size, 2 | 4 | 8 | 16 | 32).then_some(u64::from(size)));
        }
        at = if at == 0 { 512 } else { at * 2 };
    }
    Ok(None)
}

/// Whether the collection at `at` would make the library loop: its object walk, as
/// `H5HG__cache_heap_deserialize` does it, meets an object it does not step over. A collection
/// the library would refuse for other reasons (a bad version, a size past the end) does not stall.
fn stalls(file: &mut fs::File, len: u64, at: u64, size_of_lengths: u64) -> io::Result<bool> {
    let align = |x: u64| x.div_ceil(ALIGNMENT).saturating_mul(ALIGNMENT);
    let header = align(8 + size_of_lengths);
    let object_header = align(8 + size_of_lengths);
    let mut prefix = vec![0u8; header as usize];
    if at + header > len {
        return Ok(false);
    }
    file.seek(SeekFrom::Start(at))?;
    file.read_exact(&mut prefix)?;
    if prefix[4] != 1 {
        return Ok(false);
    }
    let size = decode(&prefix[8..], size_of_lengths);
    if size < MIN_COLLECTION || size > len - at {
        return Ok(false);
    }
    let mut image = vec![0u8; size as usize];
    file.seek(SeekFrom::Start(at))?;
    file.read_exact(&mut image)?;
    let mut p = header;
    while p < size {
        if p + object_header > size {
            // The tail too small for an object is free space, and ends the walk.
            return Ok(false);
        }
        let start = p as usize;
        let index = u16::from_le_bytes([image[start], image[start + 1]]);
        let object_size = decode(&image[start + 8..], size_of_lengths);
        let need = if index > 0 { object_header.saturating_add(align(object_size)) } else { object_size };
        if need == 0 {
            return Ok(true);
        }
        match p.checked_add(need) {
            Some(next) if next <= size => p = next,
            // The library reports running off the end of the collection.
            _ => return Ok(false),
        }
    }
    Ok(false)
}

/// A little-endian length of `size` bytes (sizes past 8 bytes saturate).
fn decode(bytes: &[u8], size: u64) -> u64 {
    let size = size as usize;
    if bytes[8.min(size)..size].iter().any(|&b| b != 0) {
        return u64::MAX;
    }
    bytes[..size.min(8)].iter().rev().fold(0u64, |acc, &b| (acc << 8) | u64::from(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A file of an HDF5 superblock (version 2, 8-byte lengths) and one collection of `objects`
    /// (index, size) pairs, at offset 64.
    fn file_with(objects: &[(u16, u64)]) -> tempfile::NamedTempFile {
        let mut bytes = vec![0u8; 64];
        bytes[..8].copy_from_slice(FILE_SIGNATURE);
        bytes[8] = 2;
        bytes[9] = 8;
        bytes[10] = 8;
        let mut heap = vec![0u8; MIN_COLLECTION as usize];
        heap[..4].copy_from_slice(COLLECTION_SIGNATURE);
        heap[4] = 1;
        heap[8..16].copy_from_slice(&MIN_COLLECTION.to_le_bytes());
        let mut p = 16;
        for &(index, size) in objects {
            heap[p..p + 2].copy_from_slice(&index.to_le_bytes());
            heap[p + 8..p + 16].copy_from_slice(&size.to_le_bytes());
            p += if index > 0 { 16 + size.div_ceil(8) as usize * 8 } else { size as usize };
        }
        bytes.extend(heap);
        let file = tempfile::NamedTempFile::new().unwrap();
        fs::write(file.path(), bytes).unwrap();
        file
    }

    #[test]
    fn an_object_zero_of_size_zero_is_refused_and_a_sound_collection_passes() {
        let rest = MIN_COLLECTION - 16 - 2 * 32;
        let sound = file_with(&[(1, 12), (2, 9), (0, rest)]);
        assert!(check(sound.path()).is_ok());
        let stalling = file_with(&[(1, 12), (0, 0)]);
        assert!(matches!(check(stalling.path()), Err(HeapError::Stalls(64))));
    }
}
