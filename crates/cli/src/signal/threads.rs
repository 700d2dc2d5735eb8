//! The rows of a text file read on two threads, each in turn reading a
//! block of whole lines (about [`BLOCK_BYTES`]) from the file and parsing
//! it while the other reads the next; the reader of the signal takes their
//! rows back in the file's order. Each thread parses the bytes it has just
//! read (still in its core's cache), and memory stays a few blocks, whatever
//! the file's length.

use std::fs::File;
use std::io::{BufReader, Read};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Condvar, Mutex};

use anyhow::{Result, anyhow};

use super::CHUNK_ROWS;
use super::rows::{Parsed, Rows};

/// Bytes of text in a block (whole lines).
const BLOCK_BYTES: usize = 1 << 18;

/// A block of lines as parsed: its rows up to the first bad line, and the
/// error of that line (or of reading), if any.
struct Block {
    rows: Parsed,
    error: Option<anyhow::Error>,
    end: bool,
}

/// The file as the two threads share it, taken in turn.
struct Source {
    file: File,
    /// The start of a line that goes on in the next block.
    carry: Vec<u8>,
    /// The number of the last line handed out.
    lineno: usize,
    /// Blocks handed out: block `k` goes to thread `k % 2`.
    turn: usize,
    /// The end of the file, a read error or a thread's end: no more blocks.
    done: bool,
}

/// A block of lines as read: the number of its first line, its bytes, and
/// whether it ends the file (or the read error that did).
struct Lines {
    first: usize,
    bytes: Vec<u8>,
    end: Option<Option<std::io::Error>>,
}

/// The rows of a file being read on other threads.
pub(super) struct Threads {
    /// The threads' blocks, taken in turn.
    blocks: [Receiver<Block>; 2],
    next: usize,
    /// The block being handed out, from row `taken`.
    current: Parsed,
    taken: usize,
    /// The error that follows the current block's rows.
    error: Option<anyhow::Error>,
    end: bool,
}

/// Whether the machine has a second core for [`Threads`].
pub(super) fn worthwhile() -> bool {
    std::thread::available_parallelism().is_ok_and(|n| n.get() >= 2)
}

impl Threads {
    /// Starts reading `input` after line `lineno`, its rows by `rows`
    /// (`columns` values each).
    pub(super) fn start(
        input: BufReader<File>,
        lineno: usize,
        rows: &Rows,
        columns: usize,
    ) -> Threads {
        let source = Source {
            // What the buffer holds beyond the lines read already.
            carry: input.buffer().to_vec(),
            file: input.into_inner(),
            lineno,
            turn: 0,
            done: false,
        };
        let shared = Arc::new((Mutex::new(source), Condvar::new()));
        let blocks = [0, 1].map(|me| {
            let (to, from) = sync_channel::<Block>(1);
            let (rows, shared) = (rows.clone(), Arc::clone(&shared));
            std::thread::spawn(move || read_and_parse(me, &shared, rows, columns, &to));
            from
        });
        Threads {
            blocks,
            next: 0,
            current: Parsed::default(),
            taken: 0,
            error: None,
            end: false,
        }
    }

    /// Appends rows to `out` up to [`CHUNK_ROWS`], fewer at the end of the
    /// file; the error of a bad line once the rows before it are taken.
    pub(super) fn fill(&mut self, out: &mut Parsed) -> Result<()> {
        loop {
            let k = (CHUNK_ROWS - out.len()).min(self.current.len() - self.taken);
            out.extend(&self.current, self.taken, self.taken + k);
            self.taken += k;
            if out.len() == CHUNK_ROWS {
                return Ok(());
            }
            if let Some(e) = self.error.take() {
                self.end = true;
                return Err(e);
            }
            if self.end {
                return Ok(());
            }
            let block = self.blocks[self.next]
                .recv()
                .map_err(|_| anyhow!("cannot read: the reading thread stopped"))?;
            self.next ^= 1;
            self.current = block.rows;
            self.taken = 0;
            self.error = block.error;
            self.end = block.end;
        }
    }
}

/// Thread `me` (0 or 1): on its turn, the next block of lines read from the
/// file; then its rows, parsed while the other thread reads.
fn read_and_parse(
    me: usize,
    shared: &(Mutex<Source>, Condvar),
    mut rows: Rows,
    columns: usize,
    blocks: &SyncSender<Block>,
) {
    let (lock, turns) = shared;
    while let Some(Lines { first, bytes, end }) = next_lines(me, lock, turns) {
        let mut parsed = Parsed::default();
        parsed.clear(columns);
        let mut error = rows.read_lines(&bytes, first, &mut parsed).err();
        let end = match end {
            Some(Some(e)) => {
                error = error.or_else(|| Some(anyhow!("cannot read: {e}")));
                true
            }
            Some(None) => true,
            None => error.is_some(),
        };
        let block = Block {
            rows: parsed,
            error,
            end,
        };
        if blocks.send(block).is_err() || end {
            break;
        }
    }
    // No more blocks from this thread: the other one stops at its turn.
    if let Ok(mut source) = lock.lock() {
        source.done = true;
    }
    turns.notify_all();
}

/// Waits for turn `me` and reads the next block of lines: whole lines; at
/// the end of the file, the last line whether it ends or not; after a read
/// error, not the line it cut. `None` once there are no more blocks.
fn next_lines(me: usize, lock: &Mutex<Source>, turns: &Condvar) -> Option<Lines> {
    let mut source = lock.lock().ok()?;
    while source.turn % 2 != me && !source.done {
        source = turns.wait(source).ok()?;
    }
    if source.done {
        return None;
    }
    let source = &mut *source;
    let mut bytes = std::mem::take(&mut source.carry);
    bytes.reserve(BLOCK_BYTES);
    let mut end = None;
    loop {
        // Straight into the block, without a buffer between.
        let before = bytes.len();
        match (&mut source.file)
            .take(BLOCK_BYTES as u64)
            .read_to_end(&mut bytes)
        {
            Err(e) => {
                end = Some(Some(e));
                break;
            }
            Ok(0) => {
                end = Some(None);
                break;
            }
            Ok(_) => {}
        }
        if bytes.len() >= BLOCK_BYTES && memchr::memrchr(b'\n', &bytes[before..]).is_some() {
            break;
        }
    }
    if !matches!(end, Some(None)) {
        let cut = memchr::memrchr(b'\n', &bytes).map_or(0, |i| i + 1);
        source.carry = bytes.split_off(cut);
    }
    let first = source.lineno + 1;
    source.lineno += memchr::memchr_iter(b'\n', &bytes).count();
    source.turn += 1;
    source.done = end.is_some();
    turns.notify_all();
    Some(Lines { first, bytes, end })
}
