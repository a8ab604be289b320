//! The gains-file reader (`tuner-host evaluate --gains`) on any text: it must never
//! panic, and what it accepts must be exactly what the writer gives for the values read.
#![no_main]

use libfuzzer_sys::fuzz_target;
use tuner_host::outputs::emit::{parse, render};

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    if let Ok(file) = parse(text) {
        let again = render(&file);
        assert_eq!(again, text, "accepted a file the writer would not write");
        let reread = parse(&again).map(|f| render(&f));
        assert_eq!(reread.as_deref(), Ok(text), "a second reading differs");
        // What `evaluate` does next: the configuration goes to the controller.
        let _ = pid_nostd::DualPid::new(file.config);
    }
});
