from handlegrasp.cli import main

raise SystemExit(main())
