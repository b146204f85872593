//! Standard output that ends quietly when its reader has gone.
//!
//! `outln!` panics when standard output is a pipe whose reader has closed it
//! (`gaitlab stand | head -1`). Every line the binary prints goes through
//! [`outln!`] and [`out!`] instead: a closed pipe ends the program with success and no
//! message (the reader had what it wanted), and any other write error is reported
//! and ends it with failure.

use std::io::Write;

/// Writes `args` (and a newline if asked) to standard output, or ends the program as
/// the module says.
pub fn write(args: std::fmt::Arguments<'_>, newline: bool) {
    let mut stdout = std::io::stdout().lock();
    let written = stdout
        .write_fmt(args)
        .and_then(|()| {
            if newline {
                stdout.write_all(b"\n")
            } else {
                Ok(())
            }
        })
        .and_then(|()| stdout.flush());
    match written {
        Ok(()) => {}
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => std::process::exit(0),
        Err(e) => {
            eprintln!("gaitlab: error: writing to standard output: {e}");
            std::process::exit(1);
        }
    }
}

/// `outln!` to standard output through [`write`].
macro_rules! outln {
    () => { $crate::out::write(format_args!(""), true) };
    ($($arg:tt)*) => { $crate::out::write(format_args!($($arg)*), true) };
}

/// `print!` to standard output through [`write`].
macro_rules! out {
    ($($arg:tt)*) => { $crate::out::write(format_args!($($arg)*), false) };
}
