//! A whole log read with its chunks decoded on every core: for an hour's log, decoding the
//! JSON of 720,000 periods is nearly all of a read, and the chunks are independent.
//!
//! One pass over the file keeps each chunk compressed and feeds everything else (metadata,
//! attachment, statistics) to the file's decoder, and the summary's schemas and channels to
//! a primed one. Each chunk is then decompressed, checked against its CRC and decoded by a
//! fork of the primed decoder, in parallel, and the results are joined in file order. Any
//! fault at all (damage, a cut file, a channel the summary does not list) reads the file
//! again with the sequential reader, which says what and where: this path only ever gives
//! the sequential reader's answer, sooner.

use std::fs::File;
use std::io::BufReader;
use std::path::Path;

use mcap::records::op;
use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
use rayon::prelude::*;

use super::decode::{Decoder, Stop};
use super::reader::{read_full, read_log, Finish, LogContents, READ_BUFFER_BYTES, RECORD_LIMIT_BYTES};
use super::LogError;

/// `read_log(path, tolerant)`, the chunks decoded in parallel when the file is sound.
pub fn read_log_parallel(path: &Path, tolerant: bool) -> Result<LogContents, LogError> {
    match read_sound(path) {
        Some(contents) => Ok(contents),
        None => read_log(path, tolerant),
    }
}

/// The file's records outside its chunks, decoded; its chunks, raw.
struct Pass {
    file: Decoder,
    primed: Decoder,
    /// Each chunk as a whole record: opcode, length, body.
    chunks: Vec<Vec<u8>>,
    len: u64,
    offset: u64,
}

/// The parallel read alone: `None` for any log it leaves to the sequential reader.
pub fn read_sound(path: &Path) -> Option<LogContents> {
    let pass = first_pass(path).ok()?;
    // Without the summary's definitions no chunk can be decoded on its own.
    pass.primed.cycle_channel?;
    let decoded: Vec<Result<Decoder, Stop>> = pass
        .chunks
        .par_iter()
        .map(|raw| decode_chunk(raw, &pass.primed))
        .collect();
    let mut file = pass.file;
    file.take_definitions(&pass.primed);
    for d in decoded {
        file.absorb(d.ok()?);
    }
    let finish = Finish {
        path,
        len: pass.len,
        offset: pass.offset,
        tolerant: false,
    };
    finish.contents(file, Ok(())).ok()
}

fn first_pass(path: &Path) -> Result<Pass, Stop> {
    let file = File::open(path).map_err(Stop::Io)?;
    let len = file.metadata().map_err(Stop::Io)?.len();
    let mut src = BufReader::with_capacity(READ_BUFFER_BYTES, file);
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_emit_chunks(true)
            .with_validate_data_section_crc(true)
            .with_validate_summary_section_crc(true)
            .with_check_finishes_after_end_magic(true)
            .with_record_length_limit(RECORD_LIMIT_BYTES),
    );
    let mut pass = Pass {
        file: Decoder::new(false),
        primed: Decoder::new(false),
        chunks: Vec::new(),
        len,
        offset: 0,
    };
    let mut past_data_end = false;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let got = read_full(&mut src, reader.insert(need)).map_err(Stop::Io)?;
                reader.notify_read(got);
                pass.offset += got as u64;
            }
            Ok(LinearReadEvent::Record { opcode, data }) => match opcode {
                op::CHUNK => pass.chunks.push(whole_record(opcode, data)),
                op::SCHEMA | op::CHANNEL if past_data_end => pass.primed.record(opcode, data)?,
                _ => {
                    past_data_end |= opcode == op::DATA_END;
                    pass.file.record(opcode, data)?;
                }
            },
            Err(e) => return Err(Stop::from_mcap(&e)),
        }
    }
    Ok(pass)
}

/// A record as it is in the file, for a reader of its own.
fn whole_record(opcode: u8, body: &[u8]) -> Vec<u8> {
    let mut r = Vec::with_capacity(9 + body.len());
    r.push(opcode);
    r.extend_from_slice(&(body.len() as u64).to_le_bytes());
    r.extend_from_slice(body);
    r
}

/// One chunk's records through a fork of `primed`; mcap decompresses it and checks its
/// CRC before any record of it is used.
fn decode_chunk(raw: &[u8], primed: &Decoder) -> Result<Decoder, Stop> {
    let mut d = primed.fork();
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default()
            .with_skip_start_magic(true)
            .with_skip_end_magic(true)
            .with_prevalidate_chunk_crcs(true)
            .with_record_length_limit(RECORD_LIMIT_BYTES),
    );
    let mut rest = raw;
    while let Some(event) = reader.next_event() {
        match event {
            Ok(LinearReadEvent::ReadRequest(need)) => {
                let n = need.min(rest.len());
                reader.insert(n).copy_from_slice(&rest[..n]);
                reader.notify_read(n);
                rest = &rest[n..];
            }
            Ok(LinearReadEvent::Record { opcode, data }) => d.record(opcode, data)?,
            Err(e) => return Err(Stop::from_mcap(&e)),
        }
    }
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_record_is_rebuilt_with_its_opcode_and_length() {
        let r = whole_record(op::CHUNK, &[1, 2, 3]);
        assert_eq!(r, vec![op::CHUNK, 3, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3]);
    }
}
