//! The journal of a sweep: every finished run's runs.csv line, appended as
//! its batch ends, so that a sweep killed at any point (SIGKILL, a cluster
//! pre-empting its job) can be resumed with `--resume` and run only what is
//! missing. The resumed runs.csv is byte-identical to an uninterrupted
//! run's: rows are still written in run order, each either computed now or
//! read back from the journal, and the runs are deterministic.
//!
//! **Format** (`runs.journal` beside `runs.csv`, `runs.shard-I-of-N.journal`
//! beside a shard's file), UTF-8 text, one record a line:
//!
//! ```text
//! cosim-sweep-journal 1 sweep=<hash> base=<hash> columns=<hash>
//! <run> <ok> <checksum> <runs.csv line as a JSON string>
//! …
//! ```
//!
//! The first line holds the content hashes of the sweep file, of the base
//! scenario and of runs.csv's header (its columns): a resume whose sweep
//! file or base scenario differs from the first start's is refused (exit 2)
//! instead of mixing rows of two sweeps. `<ok>` is 1 for a run that
//! succeeded, 0 for a failed one; the checksum covers the run number, the
//! flag and the line. A kill can tear only the last record (records are
//! appended, one `write` per batch): a record that does not parse or whose
//! checksum fails is dropped on resume, the file cut after the last good
//! record, and its run runs again. When the sweep ends, the journal is
//! replaced by its first line and `done <bytes> <hash> <failed>` of the
//! runs.csv written (its size, hash and count of failed runs), so a finished sweep resumed again does nothing, in a few bytes.
//!
//! **Hash**: 64-bit FNV-1a (Fowler, Noll, Vo; the parameters of
//! <http://www.isthe.com/chongo/tech/comp/fnv/>), written here so that the
//! hash of a file cannot change with the Rust toolchain, as `std`'s
//! `DefaultHasher` may. It detects edits and torn writes, not tampering.
//!
//! The journal is held under an exclusive lock (`flock`) while the sweep
//! runs: a second sweep into the same folder is refused rather than
//! interleaving its records.

use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Read, Write};
use std::os::unix::fs::FileExt;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

use crate::error::IoContext;
use crate::{Error, Result};

/// 64-bit FNV-1a, fed in pieces.
#[derive(Debug, Clone, Copy)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    /// Feeds `bytes`.
    pub fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// The hash of everything fed so far.
    pub fn value(&self) -> u64 {
        self.0
    }
}

/// FNV-1a of `bytes`.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    let mut h = Fnv1a::default();
    h.update(bytes);
    h.value()
}

/// What a journal belongs to: the content hashes of its sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Stamp {
    /// Of the sweep file's bytes.
    pub sweep: u64,
    /// Of the base scenario's bytes.
    pub base: u64,
    /// Of runs.csv's header line (the axes and the summary's columns).
    pub columns: u64,
}

const MAGIC: &str = "cosim-sweep-journal 1";

impl Stamp {
    fn line(&self) -> String {
        format!(
            "{MAGIC} sweep={:016x} base={:016x} columns={:016x}\n",
            self.sweep, self.base, self.columns
        )
    }

    fn parse(line: &str) -> Option<Stamp> {
        let rest = line.strip_prefix(MAGIC)?.strip_suffix('\n')?;
        let mut hashes = rest.split(' ').skip(1).map(|kv| kv.split_once('='));
        let mut take = |key: &str| match hashes.next()?? {
            (k, v) if k == key && v.len() == 16 => u64::from_str_radix(v, 16).ok(),
            _ => None,
        };
        let stamp = Stamp {
            sweep: take("sweep")?,
            base: take("base")?,
            columns: take("columns")?,
        };
        hashes.next().is_none().then_some(stamp)
    }
}

/// The files a journal's stamp is compared against, for the refusal's message.
#[derive(Debug, Clone)]
pub struct Sources<'a> {
    /// The sweep file.
    pub sweep: &'a Path,
    /// The base scenario.
    pub base: &'a Path,
}

/// One finished run as the journal keeps it.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// Run number in the full sweep.
    pub run: usize,
    /// Whether the run succeeded.
    pub ok: bool,
    /// Its runs.csv line, with its `\n`.
    pub line: String,
}

fn checksum(run: usize, ok: bool, json: &str) -> u64 {
    let mut h = Fnv1a::default();
    h.update(format!("{run} {} ", u8::from(ok)).as_bytes());
    h.update(json.as_bytes());
    h.value()
}

impl Record {
    fn encode(&self) -> String {
        let json = serde_json::to_string(&self.line).expect("a string serialises");
        format!(
            "{} {} {:016x} {json}\n",
            self.run,
            u8::from(self.ok),
            checksum(self.run, self.ok, &json)
        )
    }

    /// A record line (without its `\n`), or `None` where it is torn or corrupt.
    fn decode(text: &str) -> Option<Record> {
        let mut parts = text.splitn(4, ' ');
        let run: usize = parts.next()?.parse().ok()?;
        let ok = match parts.next()? {
            "1" => true,
            "0" => false,
            _ => return None,
        };
        let sum = u64::from_str_radix(parts.next()?, 16).ok()?;
        let json = parts.next()?;
        if sum != checksum(run, ok, json) {
            return None;
        }
        let line: String = serde_json::from_str(json).ok()?;
        Some(Record { run, ok, line })
    }
}

/// Where a journal stands when a sweep starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// No usable records: every run is to be done.
    Fresh,
    /// Records of an interrupted start are kept: this many runs.
    Resumed(usize),
    /// The sweep had ended and its rows file is as it was written; this
    /// many of its runs had failed.
    Complete {
        /// Runs that failed (invalid combination, divergence).
        failed: usize,
    },
}

/// An open, locked journal.
pub struct Journal {
    path: PathBuf,
    file: File,
    /// Appends from the worker threads, one batch at a time.
    append: Mutex<()>,
    /// Per run number: 0, or the byte offset (high 40 bits) and length (low
    /// 24 bits) of its record from an earlier start.
    earlier: Vec<u64>,
    header_len: u64,
    start: Start,
}

/// Longest record line a journal is asked to keep (bytes): the 24-bit
/// length of its index. A runs.csv line is far shorter (a sweep file is at
/// most 1 MiB).
const MAX_RECORD: usize = (1 << 24) - 1;

/// The journal of a rows file (`runs.csv` → `runs.journal`).
pub fn path_for(rows: &Path) -> PathBuf {
    rows.with_extension("journal")
}

impl Journal {
    /// Opens (and locks) the journal at `path` for a sweep of `runs` runs
    /// whose rows go to `rows`. Without `resume` any earlier journal is
    /// cleared; with it, the earlier records are kept if the stamp matches,
    /// and a different stamp is refused as bad input.
    pub fn open(
        path: &Path,
        stamp: Stamp,
        runs: usize,
        rows: &Path,
        resume: bool,
        sources: Sources<'_>,
    ) -> Result<Journal> {
        let file = OpenOptions::new()
            .read(true)
            .append(true)
            .create(true)
            .open(path)
            .at(path)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                return Err(Error::BadInput(format!(
                    "{}: another cosim sweep is running this sweep into the same folder; wait for it to end, or give another -o",
                    path.display()
                )))
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(Error::io(path, e)),
        }
        let mut j = Journal {
            path: path.to_path_buf(),
            file,
            append: Mutex::new(()),
            earlier: Vec::new(),
            header_len: stamp.line().len() as u64,
            start: Start::Fresh,
        };
        if resume {
            j.read_earlier(stamp, runs, rows, sources)?;
        }
        if j.start == Start::Fresh {
            j.file.set_len(0).at(path)?;
            j.earlier.clear();
            (&j.file).write_all(stamp.line().as_bytes()).at(path)?;
        }
        Ok(j)
    }

    /// Reads the records of an earlier start, refusing a different stamp;
    /// cuts a torn tail.
    fn read_earlier(
        &mut self,
        stamp: Stamp,
        runs: usize,
        rows: &Path,
        sources: Sources<'_>,
    ) -> Result<()> {
        let path = self.path.clone();
        let len = self.file.metadata().at(&path)?.len();
        if len == 0 {
            return Ok(());
        }
        let mut reader = BufReader::new(&self.file);
        let mut first = String::new();
        // A first line that is not a journal's is no journal of cosim's:
        // refuse rather than overwrite what may be someone's file.
        let not_journal = || {
            Error::BadInput(format!(
                "{}:1: not a cosim sweep journal; move it away or run without --resume",
                path.display()
            ))
        };
        (&mut reader)
            .take(4096)
            .read_line(&mut first)
            .map_err(|_| not_journal())?;
        let earlier = Stamp::parse(&first).ok_or_else(not_journal)?;
        let changed = |what: &str, file: &Path| {
            Err(Error::BadInput(
                format!(
                    "{}: the {what} {} changed since this sweep was first started (its content hash is not the journal's): ",
                    path.display(),
                    file.display()
                ) + "a resumed sweep would mix the rows of two sweeps; restore it, or run without --resume to start over",
            ))
        };
        if earlier.sweep != stamp.sweep {
            return changed("sweep file", sources.sweep);
        }
        if earlier.base != stamp.base {
            return changed("base scenario", sources.base);
        }
        if earlier.columns != stamp.columns {
            return Err(Error::BadInput(format!(
                "{}: written by a cosim whose runs.csv has other columns; run without --resume to start over",
                path.display()
            )));
        }
        self.earlier = vec![0; runs];
        let mut offset = first.len() as u64;
        let mut good_end = offset;
        let mut count = 0usize;
        let mut line = Vec::new();
        loop {
            line.clear();
            let n = (&mut reader)
                .take(MAX_RECORD as u64)
                .read_until(b'\n', &mut line)
                .at(&path)?;
            if n == 0 {
                break;
            }
            if line.last() == Some(&b'\n') {
                let text = std::str::from_utf8(&line[..n - 1]).unwrap_or("");
                if let Some(done) = text.strip_prefix("done ") {
                    if let Some(failed) = rows_match(rows, done) {
                        self.start = Start::Complete { failed };
                        return Ok(());
                    }
                    // The rows file was moved or edited: do it all again.
                    return Ok(());
                }
                if let Some(r) = Record::decode(text).filter(|r| r.run < runs) {
                    if self.earlier[r.run] == 0 {
                        count += 1;
                    }
                    self.earlier[r.run] = (offset << 24) | n as u64;
                }
                // A corrupt record in the middle is dropped (its run runs
                // again); the records after it are still whole.
                good_end = offset + n as u64;
            } else {
                // A line without its newline: the record torn by a kill
                // (or an over-long one); cut it off and append after the
                // last whole record.
                break;
            }
            offset += n as u64;
        }
        drop(reader);
        if good_end < len {
            self.file.set_len(good_end).at(&path)?;
        }
        if count > 0 {
            self.start = Start::Resumed(count);
        }
        Ok(())
    }

    /// Where this journal started.
    pub fn start(&self) -> Start {
        self.start
    }

    /// Whether an earlier start finished `run`.
    pub fn has(&self, run: usize) -> bool {
        self.earlier.get(run).is_some_and(|&e| e != 0)
    }

    /// The record an earlier start kept for `run` (checked again as read).
    pub fn earlier(&self, run: usize) -> Result<Record> {
        let packed = self.earlier.get(run).copied().unwrap_or(0);
        let (offset, len) = (packed >> 24, (packed & MAX_RECORD as u64) as usize);
        let mut buf = vec![0; len];
        self.file.read_exact_at(&mut buf, offset).at(&self.path)?;
        std::str::from_utf8(&buf)
            .ok()
            .and_then(|t| Record::decode(t.strip_suffix('\n')?))
            .filter(|r| r.run == run)
            .ok_or_else(|| {
                Error::BadInput(format!(
                    "{}: the record of run {run} changed while the sweep ran",
                    self.path.display()
                ))
            })
    }

    /// Appends finished runs, in one write.
    pub fn record(&self, records: &[Record]) -> Result<()> {
        if records.is_empty() {
            return Ok(());
        }
        let text: String = records.iter().map(Record::encode).collect();
        let _guard = self.append.lock().unwrap_or_else(|p| p.into_inner());
        (&self.file).write_all(text.as_bytes()).at(&self.path)
    }

    /// Makes the records written so far durable (past a crash of the
    /// machine, not only of the process).
    pub fn sync(&self) -> Result<()> {
        self.file.sync_data().at(&self.path)
    }

    /// The sweep ended and `rows` holds its file: the journal shrinks to its
    /// stamp and the size and hash of that file.
    pub fn finish(
        self,
        stamp: Stamp,
        rows_bytes: u64,
        rows_hash: u64,
        failed: usize,
    ) -> Result<()> {
        let text = format!(
            "{}done {rows_bytes} {rows_hash:016x} {failed}\n",
            stamp.line()
        );
        crate::report::output::write_file_atomic(&self.path, text.as_bytes())
    }

    /// The sweep was stopped: a journal with no record is removed, one with
    /// records kept for `--resume`.
    pub fn stopped(self) -> Result<()> {
        let len = self.file.metadata().at(&self.path)?.len();
        if len <= self.header_len {
            std::fs::remove_file(&self.path).at(&self.path)?;
        }
        Ok(())
    }
}

/// Whether `rows` has the size and hash of a `done` line: then its count
/// of failed runs.
fn rows_match(rows: &Path, done: &str) -> Option<usize> {
    let mut parts = done.split(' ');
    let bytes: u64 = parts.next()?.parse().ok()?;
    let hash = u64::from_str_radix(parts.next()?, 16).ok()?;
    let failed: usize = parts.next()?.parse().ok()?;
    let f = File::open(rows).ok()?;
    if f.metadata().ok()?.len() != bytes {
        return None;
    }
    let mut r = BufReader::with_capacity(1 << 16, f);
    let mut h = Fnv1a::default();
    loop {
        let n = match r.fill_buf().ok()? {
            [] => break,
            b => {
                h.update(b);
                b.len()
            }
        };
        r.consume(n);
    }
    (h.value() == hash).then_some(failed)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The FNV-1a test vectors of the reference page (64-bit, FNV-1a).
    #[test]
    fn fnv1a_reference_vectors() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv1a64(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn records_round_trip_and_detect_damage() {
        let r = Record {
            run: 42,
            ok: false,
            line: "42,0.5,\"invalid: 3:4: a, \"\"b\"\"\nc\",,\n".into(),
        };
        let text = r.encode();
        assert_eq!(text.matches('\n').count(), 1, "one line: {text}");
        let body = text.strip_suffix('\n').unwrap();
        assert_eq!(Record::decode(body), Some(r));
        // Any one byte changed, or the line cut short, is refused.
        for i in 0..body.len() {
            let mut b = body.as_bytes().to_vec();
            b[i] ^= 0x01;
            if let Ok(t) = std::str::from_utf8(&b) {
                assert_eq!(Record::decode(t), None, "byte {i} changed: {t}");
            }
            assert_eq!(Record::decode(&body[..i]), None, "cut at {i}");
        }
    }

    #[test]
    fn stamps_round_trip() {
        let s = Stamp {
            sweep: 1,
            base: u64::MAX,
            columns: 0xabc,
        };
        assert_eq!(Stamp::parse(&s.line()), Some(s));
        assert_eq!(Stamp::parse("cosim-sweep-journal 1 sweep=1\n"), None);
        assert_eq!(Stamp::parse("run,speed\n"), None);
    }
}
